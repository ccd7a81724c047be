#version 330 core
// Positions of line segment ends or points (world space), for lines.geom.glsl / points.geom.glsl.
// Interface: attribute a_position (location 0); uniforms u_view, u_projection.
layout(location = 0) in vec3 a_position;
uniform mat4 u_view;
uniform mat4 u_projection;

void main() { gl_Position = u_projection * u_view * vec4(a_position, 1.0); }
