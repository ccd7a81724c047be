#version 330 core
// Expands each point into a screen-aligned square u_size framebuffer pixels wide, moved towards the
// viewer by u_depth_bias (NDC depth); points.frag.glsl rounds it.
// Interface: uniforms u_viewport_size (framebuffer pixels), u_size, u_depth_bias.
layout(points) in;
layout(triangle_strip, max_vertices = 4) out;
uniform vec2 u_viewport_size;
uniform float u_size;
uniform float u_depth_bias;
out vec2 g_offset;  // position within the square, [-1, 1]^2

void main() {
  vec4 p = gl_in[0].gl_Position;
  if (p.w < 1e-4) return;
  vec2 half_size = vec2(u_size) / u_viewport_size * p.w;  // half the size in clip units
  float z = (p.z / p.w - u_depth_bias) * p.w;
  for (int i = 0; i < 4; ++i) {
    vec2 corner = vec2((i & 1) != 0 ? 1.0 : -1.0, (i & 2) != 0 ? 1.0 : -1.0);
    g_offset = corner;
    gl_Position = vec4(p.xy + corner * half_size, z, p.w);
    EmitVertex();
  }
  EndPrimitive();
}
