#version 330 core
// A vertical gradient behind the meshes. Interface: uniforms u_top, u_bottom (RGB).
in float v_height;
uniform vec3 u_top;
uniform vec3 u_bottom;
out vec4 o_colour;

void main() { o_colour = vec4(mix(u_bottom, u_top, clamp(v_height, 0.0, 1.0)), 1.0); }
