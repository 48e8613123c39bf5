// Reading Gmsh MSH files (see gmsh_io.hpp).
#include "aqueous/mesh/gmsh_io.hpp"

#include "aqueous/common/error.hpp"
#include "aqueous/mesh/gmsh_session.hpp"

#include <gmsh.h>

#include <filesystem>
#include <fstream>

namespace aqueous::mesh {

Mesh read_msh(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) throw InputError("mesh file '" + path + "' does not exist");
  if (!std::ifstream(path)) throw InputError("mesh file '" + path + "' cannot be opened for reading");
  detail::GmshSession session;
  detail::gmsh_call<InputError>("mesh file '" + path + "' could not be read by Gmsh", [&] { gmsh::open(path); });
  const std::string err = session.first_error();
  if (!err.empty()) throw InputError("mesh file '" + path + "' could not be read by Gmsh: " + err);
  try {
    return detail::mesh_from_current_model(1.0, "mesh file '" + path + "'");
  } catch (const InputError&) {
    throw;
  } catch (...) {
    throw InputError("mesh file '" + path + "' is not a readable tetrahedral mesh: " + detail::GmshSession::last_error());
  }
}

}  // namespace aqueous::mesh
