# tests for fullorder/fem
