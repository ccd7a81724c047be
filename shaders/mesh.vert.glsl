#version 330 core
// The surface of one mesh, drawn non-indexed: three vertices per triangle in face-index order, so
// that gl_PrimitiveID is the mesh's face index (component colours and picking rely on this).
// Interface: attributes a_position (location 0, model = world space), a_normal (location 1, the
// area-weighted vertex normal); uniforms u_view (rigid), u_projection.
layout(location = 0) in vec3 a_position;
layout(location = 1) in vec3 a_normal;
uniform mat4 u_view;
uniform mat4 u_projection;
out vec3 v_view_position;
out vec3 v_view_normal;
noperspective out vec3 v_barycentric;

void main() {
  vec4 view_position = u_view * vec4(a_position, 1.0);
  v_view_position = view_position.xyz;
  v_view_normal = mat3(u_view) * a_normal;
  int corner = gl_VertexID % 3;
  v_barycentric = vec3(corner == 0, corner == 1, corner == 2);
  gl_Position = u_projection * view_position;
}
