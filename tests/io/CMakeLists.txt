# tests for fullorder/io
