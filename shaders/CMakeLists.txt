# shaders: lands with its issue (see docs/architecture.md); holds nothing yet.
