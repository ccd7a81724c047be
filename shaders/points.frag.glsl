#version 330 core
// A round dot with a dark rim. Interface: uniform u_colour (RGBA).
in vec2 g_offset;
uniform vec4 u_colour;
out vec4 o_colour;

void main() {
  float r = length(g_offset);
  if (r > 1.0) discard;
  o_colour = r > 0.65 ? vec4(0.05, 0.05, 0.05, 1.0) : u_colour;
}
