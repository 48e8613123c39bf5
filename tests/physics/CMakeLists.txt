# tests for fullorder/physics
