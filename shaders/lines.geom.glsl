#version 330 core
// Expands each segment into a screen-aligned quad u_width framebuffer pixels wide (lines of a core
// profile are one pixel wide), moved towards the viewer by u_depth_bias (in NDC depth) so that
// lines lying on the surface are not hidden by it.
// Interface: uniforms u_viewport_size (framebuffer pixels), u_width, u_depth_bias.
layout(lines) in;
layout(triangle_strip, max_vertices = 4) out;
uniform vec2 u_viewport_size;
uniform float u_width;
uniform float u_depth_bias;

void emit(vec2 screen, vec4 clip) {
  vec2 ndc = screen * 2.0 / u_viewport_size;
  float z = clip.z / clip.w - u_depth_bias;
  gl_Position = vec4(ndc * clip.w, z * clip.w, clip.w);
  EmitVertex();
}

void main() {
  vec4 p0 = gl_in[0].gl_Position;
  vec4 p1 = gl_in[1].gl_Position;
  const float eps = 1e-4;  // clip at w = eps so that the perspective division stays finite
  if (p0.w < eps && p1.w < eps) return;
  if (p0.w < eps) p0 = mix(p0, p1, (eps - p0.w) / (p1.w - p0.w));
  if (p1.w < eps) p1 = mix(p1, p0, (eps - p1.w) / (p0.w - p1.w));
  vec2 s0 = p0.xy / p0.w * 0.5 * u_viewport_size;
  vec2 s1 = p1.xy / p1.w * 0.5 * u_viewport_size;
  vec2 d = s1 - s0;
  float len = length(d);
  vec2 dir = len > 1e-6 ? d / len : vec2(1.0, 0.0);
  vec2 across = vec2(-dir.y, dir.x) * (0.5 * u_width);
  vec2 along = dir * (0.5 * u_width);  // extend the ends so that consecutive segments join
  emit(s0 - along + across, p0);
  emit(s0 - along - across, p0);
  emit(s1 + along + across, p1);
  emit(s1 + along - across, p1);
  EndPrimitive();
}
