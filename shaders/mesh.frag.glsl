#version 330 core
// Shading of a mesh surface. The colour comes from two texture buffers: face -> slot, and per slot
// an RGB colour with flags in alpha (1: null component, drawn striped; 2: dimmed, outside a cut
// preview). Headlight shading, flat (normal from screen-space derivatives) or smooth (vertex
// normals); an optional wireframe from the barycentric coordinates.
// Interface: uniforms u_face_slot, u_slot_style (texture units), u_flat, u_wireframe, u_pixel_scale.
in vec3 v_view_position;
in vec3 v_view_normal;
noperspective in vec3 v_barycentric;
uniform isamplerBuffer u_face_slot;
uniform samplerBuffer u_slot_style;
uniform int u_flat;
uniform int u_wireframe;
uniform float u_pixel_scale;  // framebuffer pixels per logical (window) pixel
out vec4 o_colour;

void main() {
  int slot = texelFetch(u_face_slot, gl_PrimitiveID).r;
  vec4 style = slot >= 0 ? texelFetch(u_slot_style, slot) : vec4(0.6, 0.6, 0.6, 0.0);
  int flags = int(style.a + 0.5);
  vec3 to_eye = normalize(-v_view_position);
  vec3 n;
  if (u_flat != 0) {
    n = normalize(cross(dFdx(v_view_position), dFdy(v_view_position)));
    if (dot(n, to_eye) < 0.0) n = -n;
  } else {
    n = normalize(v_view_normal);
    if (!gl_FrontFacing) n = -n;  // two-sided: the inside of an open mesh is lit too
  }
  vec3 light = normalize(vec3(-0.3, 0.45, 1.0));  // a headlight, slightly from the upper left
  float diffuse = max(dot(n, light), 0.0);
  vec3 h = normalize(light + to_eye);
  float specular = pow(max(dot(n, h), 0.0), 48.0) * 0.15;
  vec3 colour = style.rgb * (0.3 + 0.7 * diffuse) + vec3(specular);
  if ((flags & 1) != 0) {
    float stripe = mod(floor((gl_FragCoord.x + gl_FragCoord.y) / (6.0 * u_pixel_scale)), 2.0);
    colour = mix(colour, colour * 0.3, stripe);
  }
  if ((flags & 2) != 0) colour = mix(colour, vec3(0.55), 0.65);
  if (u_wireframe != 0) {
    vec3 width = fwidth(v_barycentric) * u_pixel_scale;
    vec3 a = smoothstep(vec3(0.0), width, v_barycentric);
    float edge = 1.0 - min(min(a.x, a.y), a.z);
    colour = mix(colour, colour * 0.2, edge * 0.85);
  }
  o_colour = vec4(colour, 1.0);
}
