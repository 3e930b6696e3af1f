#version 450
// One match per query from the k-NN lists: the nearest train descriptor; with cross-check only
// when that train descriptor's own nearest query is this query (mutual best, as
// cv::BFMatcher(NORM_HAMMING, true) in OpenCV 4.6, ties to the lower index both ways); then Lowe's
// ratio test when ratio < 1: kept if distance < ratio * the second-nearest distance (kept when
// there is no second). Rejected queries get trainIdx -1.
layout(local_size_x_id = 0) in;

struct Match {
  int query;
  int train;
  int image;
  float distance;
};

layout(std430, binding = 0) readonly buffer QueryKnn { Match query_knn[]; };  // 2 per query
layout(std430, binding = 1) readonly buffer TrainKnn { Match train_knn[]; };  // 2 per train
layout(std430, binding = 2) readonly buffer Params {
  uint query_count;
  uint train_count;
  float ratio;
  uint cross_check;
} params;
layout(std430, binding = 3) writeonly buffer Matches { Match matches[]; };

void main() {
  const uint q = gl_GlobalInvocationID.x;
  if (q >= params.query_count) {
    return;
  }
  const Match best = query_knn[2u * q];
  const Match second = query_knn[2u * q + 1u];
  int train = best.train;
  float distance = best.distance;
  if (params.cross_check != 0u && train >= 0 && train_knn[2u * uint(train)].train != int(q)) {
    train = -1;
  }
  if (train >= 0 && params.ratio < 1.0) {
    if (second.train >= 0 && !(distance < params.ratio * second.distance)) {
      train = -1;
    }
  }
  matches[q] = Match(int(q), train, 0, train < 0 ? 0.0 : distance);
}
