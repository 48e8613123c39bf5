# tests for fullorder/mesh
