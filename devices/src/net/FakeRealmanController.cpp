#include "pamc/devices/net/FakeRealmanController.h"

#include "PosixSocket.h"
#include "pamc/devices/net/RealmanCodec.h"

#include <nlohmann/json.hpp>
#include <poll.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <deque>
#include <list>
#include <mutex>
#include <numbers>
#include <stdexcept>
#include <thread>
#include "pamc/core/Units.h"

using pamc::core::kRadPerDeg;

namespace pamc::devices {

namespace {

constexpr double kMaxStreamStep = 10.0 * kRadPerDeg;
constexpr double kMaxStreamSpeed = std::numbers::pi;  // 180 deg/s
constexpr std::size_t kMaxLine = 64 * 1024;

core::SerialChain modelOrThrow(const std::string& name) {
  auto chain = core::robotModelByName(name);
  if (!chain) throw std::invalid_argument("fake robot: unknown model \"" + name + "\" (rm65b, rm75b)");
  return *chain;
}

}  // namespace

struct FakeRealmanController::Impl {
  struct Client {
    net::Socket socket;
    std::string in;
    std::string out;
  };

  FakeRealmanOptions options;
  core::SerialChain chain;
  net::Socket listener;
  std::uint16_t bound = 0;
  net::WorkerThread worker;

  mutable std::mutex mutex;  // guards everything below
  std::list<Client> clients;
  core::JointVector q;
  core::JointVector move_from, move_to;
  double move_duration = 0.0, move_elapsed = 0.0;
  bool in_move = false;
  int arm_err = 0;
  double last_canfd = -1.0;
  bool pretty = false, silent = false;
  std::size_t chunk = 0;
  std::size_t commands = 0, state_requests = 0;
  std::deque<double> request_times;
  std::deque<ReceivedCommand> log;

  explicit Impl(FakeRealmanOptions o) : options(std::move(o)), chain(modelOrThrow(options.model)) {
    q = core::JointVector::Zero(chain.dof());
    if (options.initial_joints_rad.empty()) {
      // Elbow and wrist bent: away from the singular postures of devices.md.
      for (int i = 0; i < chain.dof(); ++i) q(i) = (i % 2 == 0 ? 10.0 : 30.0) * kRadPerDeg;
    } else {
      if (static_cast<int>(options.initial_joints_rad.size()) != chain.dof())
        throw std::invalid_argument("fake robot: " + std::to_string(options.initial_joints_rad.size()) +
                                    " initial joints for a " + std::to_string(chain.dof()) + "-joint arm");
      for (int i = 0; i < chain.dof(); ++i) q(i) = options.initial_joints_rad[static_cast<std::size_t>(i)];
    }
  }

  std::string encode(const nlohmann::json& j) const { return (pretty ? j.dump(2) : j.dump()) + "\r\n"; }

  void broadcast(const nlohmann::json& j) {
    if (silent) return;
    const std::string text = encode(j);
    for (Client& c : clients) c.out += text;
  }
  void reply(Client& c, const nlohmann::json& j) {
    if (!silent) c.out += encode(j);
  }

  nlohmann::json stateJson() const {
    nlohmann::json joints = nlohmann::json::array();
    for (int i = 0; i < chain.dof(); ++i) joints.push_back(realman::toMilliDegrees(q(i)));
    return {{"state", "current_arm_state"},
            {"arm_state", {{"joint", joints}, {"pose", realman::poseToWire(chain.forward(q) * options.reported_tool)}, {"arm_err", arm_err}, {"sys_err", 0}}}};
  }

  void fault(int code) {
    arm_err = code;
    in_move = false;
  }

  // Joints from a command's "joint" array (0.001 deg), or nullopt when absent or malformed.
  std::optional<core::JointVector> jointsOf(const nlohmann::json& cmd) const {
    const auto it = cmd.find("joint");
    if (it == cmd.end() || !it->is_array() || static_cast<int>(it->size()) != chain.dof()) return std::nullopt;
    core::JointVector target(chain.dof());
    for (int i = 0; i < chain.dof(); ++i) {
      const auto& v = (*it)[static_cast<std::size_t>(i)];
      if (!v.is_number()) return std::nullopt;
      target(i) = realman::fromMilliDegrees(v.get<double>());
      if (!std::isfinite(target(i))) return std::nullopt;
    }
    return target;
  }

  void record(const nlohmann::json& cmd, const std::string& name, double now) {
    ReceivedCommand entry{now, name, {}};
    if (name == "movej" || name == "movej_canfd")
      if (const auto target = jointsOf(cmd)) entry.joints_rad.assign(target->data(), target->data() + target->size());
    log.push_back(std::move(entry));
    while (log.size() > std::max<std::size_t>(options.command_log_limit, 1)) log.pop_front();
  }

  void handleCommand(Client& c, const nlohmann::json& cmd, double now) {
    ++commands;
    const auto named = cmd.find("command");
    const std::string name = named != cmd.end() && named->is_string() ? named->get<std::string>() : std::string();
    record(cmd, name, now);
    if (name == "get_current_arm_state") {
      ++state_requests;
      request_times.push_back(now);
      if (request_times.size() > 50) request_times.pop_front();
      reply(c, stateJson());
    } else if (name == "movej") {
      const auto target = jointsOf(cmd);
      const auto v = cmd.find("v");
      const bool v_ok = v != cmd.end() && v->is_number() && v->get<double>() > 0 && v->get<double>() <= 100;
      if (!target || !v_ok || arm_err != 0) {
        reply(c, {{"command", "movej"}, {"receive_state", false}});
        return;
      }
      if (chain.limitViolation(*target)) {
        fault(realman::kTargetOverLimit);
        reply(c, {{"command", "movej"}, {"receive_state", false}});
        return;
      }
      const core::JointVector speeds = chain.maxSpeeds() * (v->get<double>() / 100.0);
      double duration = 0.0;
      for (int i = 0; i < chain.dof(); ++i) duration = std::max(duration, std::abs((*target)(i) - q(i)) / speeds(i));
      move_from = q;
      move_to = *target;
      move_duration = duration;
      move_elapsed = 0.0;
      in_move = true;
      reply(c, {{"command", "movej"}, {"receive_state", true}});
    } else if (name == "movej_canfd") {
      const auto target = jointsOf(cmd);
      if (!target || arm_err != 0 || chain.limitViolation(*target)) return;  // the arm just does not respond
      const double dt = last_canfd < 0 ? 1.0 : std::max(now - last_canfd, 0.005);
      last_canfd = now;
      const double step = (*target - q).cwiseAbs().maxCoeff();
      if (step >= kMaxStreamStep || step / dt > kMaxStreamSpeed) {
        fault(realman::kJointOverspeed);
        return;
      }
      in_move = false;
      q = *target;
    } else if (name == "set_arm_stop" || name == "set_arm_slow_stop") {
      in_move = false;
      reply(c, {{"command", name}, {name == "set_arm_stop" ? "arm_stop" : "arm_slow_stop", true}});
    } else if (name == "clear_system_err") {
      arm_err = 0;
      reply(c, {{"command", name}, {"clear_state", true}});
    }
  }

  void advance(double dt) {
    if (!in_move) return;
    move_elapsed += dt;
    if (move_elapsed >= move_duration) {
      q = move_to;
      in_move = false;
      broadcast({{"state", "current_trajectory_state"}, {"trajectory_state", true}, {"device", 0}});
    } else {
      q = move_from + (move_to - move_from) * (move_elapsed / move_duration);
    }
  }

  void readClient(Client& c, double now) {
    std::array<char, 4096> buf{};
    const long n = net::receiveSome(c.socket, std::span(reinterpret_cast<std::uint8_t*>(buf.data()), buf.size()));
    if (n < 0) {
      c.socket.close();
      return;
    }
    c.in.append(buf.data(), static_cast<std::size_t>(n));
    for (auto end = c.in.find("\r\n"); end != std::string::npos; end = c.in.find("\r\n")) {
      const nlohmann::json cmd = nlohmann::json::parse(c.in.substr(0, end), nullptr, false);
      c.in.erase(0, end + 2);
      if (cmd.is_object()) handleCommand(c, cmd, now);
    }
    if (c.in.size() > kMaxLine) c.socket.close();
  }

  void writeClient(Client& c) {
    if (c.out.empty()) return;
    const std::size_t size = chunk > 0 ? std::min(chunk, c.out.size()) : c.out.size();
    const long n = net::sendSome(c.socket, std::span(reinterpret_cast<const std::uint8_t*>(c.out.data()), size));
    if (n < 0) {
      c.socket.close();
      return;
    }
    c.out.erase(0, static_cast<std::size_t>(n));
  }

  void run() {
    double last = net::monotonicSeconds();
    while (!worker.stopRequested()) {
      std::vector<pollfd> fds{{worker.waker().fd(), POLLIN, 0}, {listener.fd(), POLLIN, 0}};
      bool chunked_pending = false;
      {
        std::lock_guard lock(mutex);
        for (const Client& c : clients) {
          fds.push_back({c.socket.fd(), static_cast<short>(POLLIN | (c.out.empty() ? 0 : POLLOUT)), 0});
          chunked_pending |= chunk > 0 && !c.out.empty();
        }
      }
      ::poll(fds.data(), fds.size(), chunked_pending ? 1 : static_cast<int>(options.step_s * 1000));
      if (fds[0].revents) worker.waker().drain();
      if (chunked_pending) std::this_thread::sleep_for(std::chrono::microseconds(500));
      const double now = net::monotonicSeconds();
      std::lock_guard lock(mutex);
      if (fds[1].revents)
        for (net::Socket s = net::acceptTcp(listener); s.valid(); s = net::acceptTcp(listener))
          clients.push_back(Client{std::move(s), {}, {}});
      advance(now - last);
      last = now;
      std::size_t i = 2;
      for (Client& c : clients) {
        const bool readable = i < fds.size() && fds[i].fd == c.socket.fd() && (fds[i].revents & (POLLIN | POLLHUP | POLLERR));
        ++i;
        if (readable) readClient(c, now);
        if (c.socket.valid()) writeClient(c);
      }
      clients.remove_if([](const Client& c) { return !c.socket.valid(); });
    }
  }
};

FakeRealmanController::FakeRealmanController(FakeRealmanOptions options)
    : impl_(std::make_unique<Impl>(std::move(options))) {}

FakeRealmanController::~FakeRealmanController() { stop(); }

void FakeRealmanController::start() {
  if (impl_->worker.running()) return;
  std::string error;
  impl_->listener = net::listenTcp(impl_->options.host, impl_->options.port, error);
  if (!impl_->listener.valid()) throw std::runtime_error("fake Realman controller: " + error);
  impl_->bound = net::boundPort(impl_->listener);
  impl_->worker.start([this] { impl_->run(); });
}

void FakeRealmanController::stop() {
  if (!impl_->worker.running()) return;
  impl_->worker.stop();
  std::lock_guard lock(impl_->mutex);
  impl_->clients.clear();
  impl_->listener.close();
}

std::uint16_t FakeRealmanController::port() const { return impl_->bound; }

std::vector<double> FakeRealmanController::joints() const {
  std::lock_guard lock(impl_->mutex);
  return {impl_->q.data(), impl_->q.data() + impl_->q.size()};
}

int FakeRealmanController::armError() const {
  std::lock_guard lock(impl_->mutex);
  return impl_->arm_err;
}

bool FakeRealmanController::moving() const {
  std::lock_guard lock(impl_->mutex);
  return impl_->in_move;
}

std::size_t FakeRealmanController::commandsReceived() const {
  std::lock_guard lock(impl_->mutex);
  return impl_->commands;
}

std::size_t FakeRealmanController::stateRequests() const {
  std::lock_guard lock(impl_->mutex);
  return impl_->state_requests;
}

std::size_t FakeRealmanController::clientCount() const {
  std::lock_guard lock(impl_->mutex);
  return impl_->clients.size();
}

double FakeRealmanController::meanStateRequestInterval() const {
  std::lock_guard lock(impl_->mutex);
  const auto& t = impl_->request_times;
  if (t.size() < 2) return 0.0;
  return (t.back() - t.front()) / static_cast<double>(t.size() - 1);
}

std::vector<ReceivedCommand> FakeRealmanController::commandLog() const {
  std::lock_guard lock(impl_->mutex);
  return {impl_->log.begin(), impl_->log.end()};
}

void FakeRealmanController::setPretty(bool pretty) {
  std::lock_guard lock(impl_->mutex);
  impl_->pretty = pretty;
}

void FakeRealmanController::setChunkSize(std::size_t bytes) {
  std::lock_guard lock(impl_->mutex);
  impl_->chunk = bytes;
}

void FakeRealmanController::setSilent(bool silent) {
  std::lock_guard lock(impl_->mutex);
  impl_->silent = silent;
}

void FakeRealmanController::injectError(int code) {
  std::lock_guard lock(impl_->mutex);
  impl_->fault(code);
}

void FakeRealmanController::sendRaw(const std::string& bytes) {
  std::lock_guard lock(impl_->mutex);
  for (Impl::Client& c : impl_->clients) c.out += bytes;
  impl_->worker.waker().wake();
}

void FakeRealmanController::dropClients() {
  std::lock_guard lock(impl_->mutex);
  impl_->clients.clear();
}

}  // namespace pamc::devices
