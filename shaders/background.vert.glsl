#version 330 core
// A triangle covering the viewport (no attributes: drawn with glDrawArrays(GL_TRIANGLES, 0, 3)).
// Interface: none.
out float v_height;  // 0 at the bottom of the viewport, 1 at the top

void main() {
  vec2 p = vec2((gl_VertexID << 1) & 2, gl_VertexID & 2);
  v_height = p.y;
  gl_Position = vec4(p * 2.0 - 1.0, 0.999, 1.0);
}
