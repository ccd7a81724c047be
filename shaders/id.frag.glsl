#version 330 core
// The ID buffer for picking: face index + 1 (0 means background) into an R32UI colour target.
// Used with mesh.vert.glsl. Interface: no uniforms.
out uint o_id;

void main() { o_id = uint(gl_PrimitiveID) + 1u; }
