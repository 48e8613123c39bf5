#pragma once
// Internal to fullorder/mesh: a scoped Gmsh API session and the conversion of the
// current Gmsh model's mesh into our Mesh. Declared without <gmsh.h> so only the
// .cpp files of this folder see Gmsh.
#include "aqueous/mesh/mesh.hpp"

#include <functional>
#include <mutex>
#include <string>

namespace aqueous::mesh::detail {

using LogFn = std::function<void(const std::string&)>;

/// RAII guard: gmsh::initialize() on construction, gmsh::finalize() on
/// destruction (also when an exception unwinds). Gmsh is a process-wide
/// singleton, so sessions are serialised by a mutex. Terminal output is off;
/// Gmsh's own messages are forwarded to `log` (if given) by flush_log().
class GmshSession {
public:
  explicit GmshSession(LogFn log = {});
  ~GmshSession();
  GmshSession(const GmshSession&) = delete;
  GmshSession& operator=(const GmshSession&) = delete;

  /// Forwards Gmsh messages logged since the last call to the log callback.
  void flush_log();
  /// First "Error:" message Gmsh logged in this session ("" if none).
  std::string first_error() const;
  /// Message of the last Gmsh error ("" if none), for exception texts.
  static std::string last_error();

private:
  std::unique_lock<std::mutex> lock_;
  LogFn log_;
  std::size_t n_forwarded_ = 0;
};

/// Runs a Gmsh call sequence, turning Gmsh's non-standard exceptions into
/// Error(what + ": " + Gmsh's last error).
template <class Error, class F>
void gmsh_call(const std::string& what, F&& f) {
  try {
    f();
  } catch (const std::exception&) {
    throw;
  } catch (...) {
    const std::string e = GmshSession::last_error();
    throw Error(what + (e.empty() ? std::string() : ": " + e));
  }
}

/// Converts the mesh of the current Gmsh model into a Mesh: linear tetrahedra of
/// every volume physical group (re-oriented to positive volume), triangles of
/// every surface physical group, compact 0-based numbering of the vertices used
/// by tetrahedra, coordinates multiplied by scale_to_m.
/// @throws InputError if the model holds no tetrahedra in a volume group or a
///         tagged triangle uses a vertex no tetrahedron has.
Mesh mesh_from_current_model(double scale_to_m, const std::string& source);

}  // namespace aqueous::mesh::detail
