# filled in by the owner of common/mesh
