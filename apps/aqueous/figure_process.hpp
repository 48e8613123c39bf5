#pragma once
// The figures of an output folder: scripts/figures.py run by Debian's /usr/bin/python3 (the
// installed copy in <prefix>/share/aqueous/scripts, else the source tree's). A figure's
// failure prints one line and is not an error of the command.
#include <string>

#include <sys/types.h>

namespace aqueous::app {

/// Draws the figures of out_dir now and waits for them.
void draw_figures(const std::string& out_dir, const std::string& command);

/// figures.py started before its data exist (`figures.py --wait DIR`): Python and matplotlib
/// load while the command computes, which is most of a figure's time for a short command.
/// draw() lets it read DIR and waits for it; a process never told to draw (the command
/// failed) is stopped when this object goes.
class FigureProcess {
public:
  FigureProcess(std::string out_dir, std::string command);
  ~FigureProcess();
  FigureProcess(const FigureProcess&) = delete;
  FigureProcess& operator=(const FigureProcess&) = delete;
  /// Draws and waits; a failure prints one line.
  void draw();

private:
  /// Tells the script to draw (or stops it), closes the pipe and waits; true if it drew and exited 0.
  bool finish(bool draw);
  std::string out_dir_, command_;
  pid_t child_ = -1;
  int to_child_ = -1;
};

}  // namespace aqueous::app
