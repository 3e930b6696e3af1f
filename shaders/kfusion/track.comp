#version 450
// SLAMBench's trackKernel: projective data association. Each pixel of the input vertex/normal
// maps (one pyramid level, camera frame) is moved into the world by the current pose estimate,
// projected into the reference maps (world frame, full compute size, from the last raycast) and
// compared with the reference point there. Output: the point-to-plane residual
//   error = n_ref . (v_ref - T v),  J = [n_ref, (T v) x n_ref]
// (so that error(exp(x) T) ~ error - J x for the twist x = (translation, rotation)), or a failure
// code. Failure rows are written in full (zero error and J) so the output is deterministic.
// Beyond SLAMBench: a pixel whose vertex is zero (no depth) is "no input" too, as SLAMBench's
// vertex2normal never looks at the centre pixel and may give it a normal; and a point behind the
// reference camera is "not in image" rather than projected through it.
layout(local_size_x = 8, local_size_y = 8) in;
layout(constant_id = 0) const uint IN_WIDTH = 320;
layout(constant_id = 1) const uint IN_HEIGHT = 240;
layout(constant_id = 2) const uint REF_WIDTH = 320;
layout(constant_id = 3) const uint REF_HEIGHT = 240;
layout(constant_id = 4) const float DIST_THRESHOLD_M = 0.1;
layout(constant_id = 5) const float NORMAL_THRESHOLD = 0.8;

layout(std430, binding = 0) readonly buffer InVertex { vec4 in_vertex[]; };
layout(std430, binding = 1) readonly buffer InNormal { vec4 in_normal[]; };
layout(std430, binding = 2) readonly buffer RefVertex { vec4 ref_vertex[]; };
layout(std430, binding = 3) readonly buffer RefNormal { vec4 ref_normal[]; };
layout(std430, binding = 4) readonly buffer TrackParams {
  mat4 world_from_camera;  // Ttrack
  mat4 reference_view;     // K * inverse(raycast pose)
} params;
// TrackData as two uvec4: (error, J0, J1, J2), (J3, J4, J5, result). Integer stores keep the
// bits exactly.
layout(std430, binding = 5) writeonly buffer TrackOutput { uvec4 track_words[]; };

const float INVALID_NORMAL = -2.0;
const int TRACK_OK = 1;
const int TRACK_NO_INPUT = -1;
const int TRACK_NOT_IN_IMAGE = -2;
const int TRACK_NO_REFERENCE = -3;
const int TRACK_TOO_FAR = -4;
const int TRACK_WRONG_NORMAL = -5;

// One pixel's association. One path for every pixel, the result code picked in SLAMBench's
// order, and one store: on lavapipe's 8-lane SIMD an early return per code would run every
// branch's store anyway.
void track_pixel(uint i, mat4 world_from_camera, mat4 reference_view) {
  const vec3 normal = in_normal[i].xyz;
  const vec3 vertex = in_vertex[i].xyz;
  const vec3 projected_vertex = (world_from_camera * vec4(vertex, 1.0)).xyz;
  const vec3 camera_pixel = (reference_view * vec4(projected_vertex, 1.0)).xyz;
  const vec2 proj = camera_pixel.xy / camera_pixel.z + 0.5;
  // Written so that NaN and points behind the reference camera fail.
  const bool in_image = camera_pixel.z > 0.0 && proj.x >= 0.0 &&
                        proj.x <= float(REF_WIDTH - 1u) && proj.y >= 0.0 &&
                        proj.y <= float(REF_HEIGHT - 1u);
  const uint r = in_image ? uint(proj.y) * REF_WIDTH + uint(proj.x) : 0u;
  const vec3 reference_normal = ref_normal[r].xyz;
  const vec3 diff = ref_vertex[r].xyz - projected_vertex;
  const vec3 projected_normal = mat3(world_from_camera) * normal;

  int result = TRACK_OK;
  if (normal.x == INVALID_NORMAL || vertex.z == 0.0) {
    result = TRACK_NO_INPUT;
  } else if (!in_image) {
    result = TRACK_NOT_IN_IMAGE;
  } else if (reference_normal.x == INVALID_NORMAL) {
    result = TRACK_NO_REFERENCE;
  } else if (length(diff) > DIST_THRESHOLD_M) {
    result = TRACK_TOO_FAR;
  } else if (dot(projected_normal, reference_normal) < NORMAL_THRESHOLD) {
    result = TRACK_WRONG_NORMAL;
  }
  const bool ok = result == TRACK_OK;
  const float error = ok ? dot(reference_normal, diff) : 0.0;
  const vec3 j_translation = ok ? reference_normal : vec3(0.0);
  const vec3 j_rotation = ok ? cross(projected_vertex, reference_normal) : vec3(0.0);
  track_words[2u * i] = floatBitsToUint(vec4(error, j_translation));
  track_words[2u * i + 1u] = uvec4(floatBitsToUint(j_rotation), uint(result));
}

void main() {
  const uvec2 pixel = gl_GlobalInvocationID.xy;
  if (pixel.x < IN_WIDTH && pixel.y < IN_HEIGHT) {
    track_pixel(pixel.y * IN_WIDTH + pixel.x, params.world_from_camera, params.reference_view);
  }
}
