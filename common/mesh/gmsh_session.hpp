#pragma once
// Internal to valvesim_mesh (includes gmsh.h; never include from a public header).
//
// What the gmsh readers (read_gmsh.cpp, read_surface.cpp) share: one process-wide
// lock, a quiet session that always finalises, opening a file with gmsh's errors
// turned into valvesim::Error, and element descriptions for messages.
#include <gmsh.h>

#include <mutex>
#include <string>
#include <vector>

#include "common/core/error.hpp"

namespace valvesim::mesh::detail {

/// gmsh keeps one global model: every reader locks this for the whole session.
std::mutex& gmsh_mutex();

/// Initialises gmsh quietly and always finalises it. Hold gmsh_mutex() around it.
class GmshSession {
 public:
  GmshSession() {
    gmsh::initialize(0, nullptr, false);
    gmsh::option::setNumber("General.Terminal", 0);
  }
  ~GmshSession() {
    try {
      gmsh::finalize();
    } catch (...) {  // never throw from a destructor
    }
  }
  GmshSession(const GmshSession&) = delete;
  GmshSession& operator=(const GmshSession&) = delete;
};

/// gmsh::open(path) in the current session; gmsh's exceptions (std::string or
/// std::exception) become Error("gmsh cannot read the file: ...", where, fix).
void open_in_gmsh(const std::string& path, const ErrorContext& where, const std::string& fix);

/// "Hexahedron 8 (gmsh type 5)".
std::string element_name(int type);

/// Number of elements of `type` in the open model.
std::size_t element_count(int type);

/// "12 Hexahedron 8 (gmsh type 5), 40 Quadrilateral 4 (gmsh type 3)" for the given
/// types of the open model; "no elements at all" when empty.
std::string describe_elements(const std::vector<int>& types);

}  // namespace valvesim::mesh::detail
