// `dockline guidance graph -o FILE.png`: the docking sequence drawn with OpenCV (no
// Graphviz on the vehicle computer), like the paper's SMACH viewer (Fig. 15).
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "dockline/base/error.hpp"
#include "dockline/guidance/docking_sequence.hpp"

namespace dockline::guidance {

void write_state_graph_png(const std::string& path, std::optional<State> active) {
  const int bw = 230, bh = 44, gap = 30, x0 = 260, y0 = 40;
  const int rows = 12;  // IDLE .. RECOVERED
  cv::Mat img(y0 * 2 + rows * bh + (rows - 1) * gap, 900, CV_8UC3, cv::Scalar(255, 255, 255));
  auto box = [&](State s) {
    const int i = static_cast<int>(s);
    if (s == State::Aborted) return cv::Rect(x0 + bw + 170, y0 + 4 * (bh + gap), bw, bh);
    if (s == State::Failed) return cv::Rect(x0 + bw + 170, y0 + 7 * (bh + gap), bw, bh);
    return cv::Rect(x0, y0 + i * (bh + gap), bw, bh);
  };
  const cv::Scalar ink(40, 40, 40), retry(60, 60, 200), ok(40, 140, 40);
  for (int i = 0; i < kStateCount; ++i) {
    const State s = static_cast<State>(i);
    cv::Rect r = box(s);
    cv::Scalar fill(255, 255, 255);
    if (s == State::Aborted || s == State::Failed) fill = cv::Scalar(208, 208, 242);
    if (s == State::Recovered) fill = cv::Scalar(212, 242, 208);
    if (active && *active == s) fill = cv::Scalar(66, 194, 245);
    cv::rectangle(img, r, fill, cv::FILLED);
    cv::rectangle(img, r, ink, active && *active == s ? 3 : 1, cv::LINE_AA);
    int base = 0;
    cv::Size ts = cv::getTextSize(state_name(s), cv::FONT_HERSHEY_SIMPLEX, 0.6, 1, &base);
    cv::putText(img, state_name(s), {r.x + (r.width - ts.width) / 2, r.y + (r.height + ts.height) / 2},
                cv::FONT_HERSHEY_SIMPLEX, 0.6, ink, 1, cv::LINE_AA);
  }
  int retry_lane = 0;
  for (auto& e : state_graph()) {
    cv::Rect a = box(e.from), b = box(e.to);
    const int ia = static_cast<int>(e.from), ib = static_cast<int>(e.to);
    if (e.to == State::Aborted || e.to == State::Failed || e.from == State::Aborted || e.from == State::Failed) continue;
    if (ib == ia + 1 || (ib > ia && ib <= static_cast<int>(State::Recovered))) {
      cv::Point p(a.x + a.width / 2 + (ib - ia - 1) * 40, a.y + a.height), q(b.x + b.width / 2 + (ib - ia - 1) * 40, b.y);
      cv::arrowedLine(img, p, q, ok, 1, cv::LINE_AA, 0, 8.0 / std::max(1.0, cv::norm(q - p)));
      cv::putText(img, e.label, {p.x + 6, (p.y + q.y) / 2 + 4}, cv::FONT_HERSHEY_SIMPLEX, 0.4, ok, 1, cv::LINE_AA);
    } else if (ib < ia) {
      // Retries run up the left side, one lane each.
      const int lane = x0 - 20 - (retry_lane++ % 6) * 18;
      cv::Point p(a.x, a.y + a.height / 2), q(b.x, b.y + b.height / 2);
      cv::line(img, p, {lane, p.y}, retry, 1, cv::LINE_AA);
      cv::line(img, {lane, p.y}, {lane, q.y}, retry, 1, cv::LINE_AA);
      cv::arrowedLine(img, {lane, q.y}, q, retry, 1, cv::LINE_AA, 0, 0.3);
    }
  }
  cv::putText(img, "retry (lost detection, timeout): back off to the previous state's last known position", {10, 22},
              cv::FONT_HERSHEY_SIMPLEX, 0.45, retry, 1, cv::LINE_AA);
  // Every active state may end in ABORTED (command, unsafe) or FAILED (retries exhausted).
  for (State end : {State::Aborted, State::Failed}) {
    cv::Rect r = box(end);
    cv::Point q(r.x, r.y + r.height / 2);
    cv::arrowedLine(img, {x0 + bw + 10, q.y}, q, cv::Scalar(80, 80, 80), 1, cv::LINE_AA, 0, 0.08);
    cv::putText(img, end == State::Aborted ? "abort / unsafe (any state)" : "retries exhausted", {x0 + bw + 12, q.y - 8},
                cv::FONT_HERSHEY_SIMPLEX, 0.4, cv::Scalar(80, 80, 80), 1, cv::LINE_AA);
    cv::putText(img, "-> safe position; reset -> IDLE", {r.x, r.y + r.height + 16}, cv::FONT_HERSHEY_SIMPLEX, 0.4,
                cv::Scalar(80, 80, 80), 1, cv::LINE_AA);
  }
  if (!cv::imwrite(path, img)) throw Error("cannot write " + path);
}

}  // namespace dockline::guidance
