#version 330 core
// One colour for every fragment of a line. Interface: uniform u_colour (RGBA).
uniform vec4 u_colour;
out vec4 o_colour;

void main() { o_colour = u_colour; }
