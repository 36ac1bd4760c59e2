#pragma once
// A take on a time line (the Takes panel's): the take's duration as a bar with a seconds scale,
// its points as ticks (a keyframed take's keyframes; a recorded take's streamed targets, dense),
// a scrub handle the operator drags (or clicks) to a take time, and the playhead of a play.
//
// Usage: timeline.setTake(duration_s, ticks_s); connect scrubbed(t) to show the posture there;
// timeline.setPlayhead(t) while playing. setScrubTime() moves the handle as a drag would (tests,
// the screenshot). GUI thread only.

#include <QWidget>

#include <optional>
#include <vector>

namespace pamc::ui {

class TakeTimeline : public QWidget {
  Q_OBJECT

 public:
  explicit TakeTimeline(QWidget* parent = nullptr);

  // A take of this duration (s) with points at these times; a duration of 0 shows no take.
  // Clears the scrub and the playhead.
  void setTake(double duration_s, std::vector<double> ticks_s);
  void clear() { setTake(0.0, {}); }
  double duration() const { return duration_; }
  const std::vector<double>& ticks() const { return ticks_; }

  // The scrub handle's take time (clamped to the take); nullopt removes it (scrubCleared()).
  void setScrubTime(std::optional<double> t_s);
  const std::optional<double>& scrubTime() const { return scrub_; }
  // The play's take time, drawn as a line (nullopt: none).
  void setPlayhead(std::optional<double> t_s);
  const std::optional<double>& playhead() const { return playhead_; }

  // The take time at a widget x, and back (the bar's inner span).
  double timeAt(int x) const;
  int xAt(double t_s) const;

  QSize sizeHint() const override;
  QSize minimumSizeHint() const override;

 signals:
  void scrubbed(double t_s);
  void scrubCleared();

 protected:
  void paintEvent(QPaintEvent* event) override;
  void mousePressEvent(QMouseEvent* event) override;
  void mouseMoveEvent(QMouseEvent* event) override;
  void mouseReleaseEvent(QMouseEvent* event) override;

 private:
  QRect bar() const;

  double duration_ = 0.0;
  std::vector<double> ticks_;
  std::optional<double> scrub_;
  std::optional<double> playhead_;
  bool dragging_ = false;
};

}  // namespace pamc::ui
