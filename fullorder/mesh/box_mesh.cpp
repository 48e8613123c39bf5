// implemented by the fem work package (see box_mesh.hpp)
#include "mesh/box_mesh.hpp"
