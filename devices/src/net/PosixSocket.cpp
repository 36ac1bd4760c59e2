#include "PosixSocket.h"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netdb.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <stdexcept>

namespace pamc::devices::net {

namespace {

void makeNonBlocking(int fd) {
  const int flags = ::fcntl(fd, F_GETFL, 0);
  ::fcntl(fd, F_SETFL, flags | O_NONBLOCK);
}
void setNoDelay(int fd) {
  const int one = 1;
  ::setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
}
std::string errnoText() { return std::strerror(errno); }

// The first of host:port's addresses (of socktype) on which a non-blocking socket is made and
// connect(socket, address, service) succeeds, each tried in turn; an invalid Socket with error
// saying why the last one failed (connect sets it) when none does.
template <class Connect>
Socket firstAddress(const std::string& host, std::uint16_t port, int socktype, std::string& error, Connect connect) {
  addrinfo hints{};
  hints.ai_family = AF_UNSPEC;
  hints.ai_socktype = socktype;
  addrinfo* found = nullptr;
  const std::string service = std::to_string(port);
  if (const int rc = ::getaddrinfo(host.c_str(), service.c_str(), &hints, &found); rc != 0) {
    error = "cannot resolve " + host + ": " + ::gai_strerror(rc);
    return {};
  }
  error = "no address for " + host;
  Socket connected;
  for (addrinfo* a = found; a && !connected.valid(); a = a->ai_next) {
    Socket s(::socket(a->ai_family, a->ai_socktype | SOCK_CLOEXEC, a->ai_protocol));
    if (!s.valid()) {
      error = "socket: " + errnoText();
      continue;
    }
    makeNonBlocking(s.fd());
    if (connect(s, *a, service)) connected = std::move(s);
  }
  ::freeaddrinfo(found);
  if (connected.valid()) error.clear();
  return connected;
}

}  // namespace

Socket& Socket::operator=(Socket&& other) noexcept {
  if (this != &other) {
    close();
    fd_ = other.release();
  }
  return *this;
}

int Socket::release() {
  const int fd = fd_;
  fd_ = -1;
  return fd;
}

void Socket::close() {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
}

Socket connectTcp(const std::string& host, std::uint16_t port, double timeout_s, std::string& error) {
  return firstAddress(host, port, SOCK_STREAM, error, [&](const Socket& s, const addrinfo& a, const std::string& service) {
    setNoDelay(s.fd());
    if (::connect(s.fd(), a.ai_addr, a.ai_addrlen) == 0) return true;
    if (errno != EINPROGRESS) {
      error = "connect to " + host + ":" + service + ": " + errnoText();
      return false;
    }
    pollfd p{s.fd(), POLLOUT, 0};
    if (::poll(&p, 1, static_cast<int>(timeout_s * 1000)) <= 0) {
      error = "connect to " + host + ":" + service + ": timed out";
      return false;
    }
    int so_error = 0;
    socklen_t len = sizeof so_error;
    ::getsockopt(s.fd(), SOL_SOCKET, SO_ERROR, &so_error, &len);
    if (so_error != 0) {
      error = "connect to " + host + ":" + service + ": " + std::strerror(so_error);
      return false;
    }
    return true;
  });
}

Socket listenTcp(const std::string& host, std::uint16_t port, std::string& error) {
  Socket s(::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0));
  if (!s.valid()) {
    error = "socket: " + errnoText();
    return {};
  }
  const int one = 1;
  ::setsockopt(s.fd(), SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(port);
  if (::inet_pton(AF_INET, host.c_str(), &addr.sin_addr) != 1) {
    error = "listen address must be an IPv4 address, got \"" + host + "\"";
    return {};
  }
  if (::bind(s.fd(), reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0) {
    error = "bind " + host + ":" + std::to_string(port) + ": " + errnoText();
    return {};
  }
  if (::listen(s.fd(), 8) != 0) {
    error = "listen: " + errnoText();
    return {};
  }
  makeNonBlocking(s.fd());
  return s;
}

std::uint16_t boundPort(const Socket& socket) {
  sockaddr_in addr{};
  socklen_t len = sizeof addr;
  if (::getsockname(socket.fd(), reinterpret_cast<sockaddr*>(&addr), &len) != 0) return 0;
  return ntohs(addr.sin_port);
}

Socket acceptTcp(const Socket& listener) {
  Socket s(::accept4(listener.fd(), nullptr, nullptr, SOCK_NONBLOCK | SOCK_CLOEXEC));
  if (s.valid()) setNoDelay(s.fd());
  return s;
}

Socket connectUdp(const std::string& host, std::uint16_t port, std::string& error) {
  return firstAddress(host, port, SOCK_DGRAM, error, [&](const Socket& s, const addrinfo& a, const std::string& service) {
    if (::connect(s.fd(), a.ai_addr, a.ai_addrlen) == 0) return true;
    error = "UDP to " + host + ":" + service + ": " + errnoText();
    return false;
  });
}

bool sendDatagram(const Socket& socket, std::span<const std::uint8_t> datagram, std::string& error) {
  const ssize_t n = ::send(socket.fd(), datagram.data(), datagram.size(), MSG_NOSIGNAL);
  if (n == static_cast<ssize_t>(datagram.size())) return true;
  if (n >= 0) {
    error = "datagram cut short: " + std::to_string(n) + " of " + std::to_string(datagram.size()) + " bytes sent";
  } else if (errno == ECONNREFUSED) {
    error = "the destination refused a datagram (nothing listening on that port)";
  } else if (errno == EAGAIN || errno == EWOULDBLOCK) {
    error = "send buffer full: datagram dropped";
  } else {
    error = "send: " + errnoText();
  }
  return false;
}

long sendSome(const Socket& socket, std::span<const std::uint8_t> data) {
  if (data.empty()) return 0;
  const ssize_t n = ::send(socket.fd(), data.data(), data.size(), MSG_NOSIGNAL);
  if (n >= 0) return n;
  if (errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR) return 0;
  return -1;
}

bool sendAll(const Socket& socket, std::span<const std::uint8_t> data, double timeout_s) {
  const double deadline = monotonicSeconds() + timeout_s;
  while (!data.empty()) {
    const long n = sendSome(socket, data);
    if (n < 0) return false;
    data = data.subspan(static_cast<std::size_t>(n));
    if (data.empty()) break;
    const double left = deadline - monotonicSeconds();
    if (left <= 0) return false;
    pollfd p{socket.fd(), POLLOUT, 0};
    ::poll(&p, 1, static_cast<int>(left * 1000) + 1);
  }
  return true;
}

long receiveSome(const Socket& socket, std::span<std::uint8_t> buffer) {
  const ssize_t n = ::recv(socket.fd(), buffer.data(), buffer.size(), 0);
  if (n > 0) return n;
  if (n == 0) return -1;
  if (errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR) return 0;
  return -1;
}

Waker::Waker() {
  int fds[2];
  if (::pipe2(fds, O_NONBLOCK | O_CLOEXEC) != 0) throw std::runtime_error("pipe: " + errnoText());
  read_fd_ = fds[0];
  write_fd_ = fds[1];
}

Waker::~Waker() {
  ::close(read_fd_);
  ::close(write_fd_);
}

void Waker::wake() {
  const char c = 1;
  [[maybe_unused]] const ssize_t n = ::write(write_fd_, &c, 1);
}

void Waker::drain() {
  char buf[64];
  while (::read(read_fd_, buf, sizeof buf) > 0) {
  }
}

bool WorkerThread::running() const {
  std::lock_guard lock(mutex_);
  return running_;
}

bool WorkerThread::start(std::function<void()> loop) {
  std::lock_guard lock(mutex_);
  if (running_) return false;
  running_ = true;
  stopping_ = false;
  thread_ = std::thread(std::move(loop));
  return true;
}

void WorkerThread::stop() {
  {
    std::lock_guard lock(mutex_);
    if (!running_) return;
    running_ = false;
  }
  stopping_ = true;
  waker_.wake();
  if (thread_.joinable()) thread_.join();
}

void WorkerThread::pause(double seconds) {
  pollfd p{waker_.fd(), POLLIN, 0};
  ::poll(&p, 1, static_cast<int>(seconds * 1000));
  waker_.drain();
}

double monotonicSeconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

}  // namespace pamc::devices::net
