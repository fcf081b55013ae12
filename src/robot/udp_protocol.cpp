#include "baton/robot/udp_protocol.hpp"

#include <cstring>

namespace baton::robot::udp {

namespace {

class Writer {
 public:
  explicit Writer(std::span<std::byte> out) : out_(out) {}
  template <class T>
  void put(const T& v) noexcept {
    if (k_ + sizeof(T) <= out_.size()) std::memcpy(out_.data() + k_, &v, sizeof(T));
    k_ += sizeof(T);
  }
  template <class T, std::size_t N>
  void put(const std::array<T, N>& a) noexcept {
    for (const T& v : a)
      put(v);
  }
  std::size_t size() const noexcept { return k_ <= out_.size() ? k_ : 0; }

 private:
  std::span<std::byte> out_;
  std::size_t k_ = 0;
};

class Reader {
 public:
  explicit Reader(std::span<const std::byte> in) : in_(in) {}
  template <class T>
  void get(T& v) noexcept {
    if (k_ + sizeof(T) <= in_.size()) std::memcpy(&v, in_.data() + k_, sizeof(T));
    k_ += sizeof(T);
  }
  template <class T, std::size_t N>
  void get(std::array<T, N>& a) noexcept {
    for (T& v : a)
      get(v);
  }

 private:
  std::span<const std::byte> in_;
  std::size_t k_ = 0;
};

void header(Writer& w, Type type, std::uint32_t sequence) noexcept {
  w.put(kMagic);
  w.put(kVersion);
  w.put(static_cast<std::uint16_t>(type));
  w.put(sequence);
}

Decode check(std::span<const std::byte> in, std::size_t size, Type type, Reader& r,
             std::uint32_t& sequence) noexcept {
  if (in.size() < kHeaderSize) return Decode::wrong_size;
  std::uint32_t magic = 0;
  std::uint16_t version = 0, t = 0;
  r.get(magic);
  r.get(version);
  r.get(t);
  r.get(sequence);
  if (magic != kMagic) return Decode::bad_magic;
  if (version != kVersion) return Decode::bad_version;
  if (t != static_cast<std::uint16_t>(type)) return Decode::wrong_type;
  if (in.size() != size) return Decode::wrong_size;
  return Decode::ok;
}

}  // namespace

std::string_view to_string(Decode d) noexcept {
  switch (d) {
    case Decode::ok:
      return "ok";
    case Decode::wrong_size:
      return "wrong size";
    case Decode::bad_magic:
      return "not a baton datagram";
    case Decode::bad_version:
      return "another protocol version";
    case Decode::wrong_type:
      return "another message type";
  }
  return "?";
}

std::size_t encode(const StateMessage& m, std::span<std::byte> out) noexcept {
  Writer w(out);
  header(w, Type::state, m.sequence);
  w.put(m.time);
  w.put(m.q);
  w.put(m.dq);
  w.put(m.wrench);
  w.put(m.hand);
  w.put(m.hand_closure);
  w.put(m.flags);
  w.put(m.dq_c);
  w.put(m.ddq_c);
  return w.size();
}

std::size_t encode(const CommandMessage& m, std::span<std::byte> out) noexcept {
  Writer w(out);
  header(w, Type::command, m.sequence);
  w.put(m.state_sequence);
  w.put(m.state_time);
  w.put(m.qdot);
  w.put(m.hand);
  w.put(m.flags);
  return w.size();
}

std::size_t encode(const ObjectMessage& m, std::span<std::byte> out) noexcept {
  Writer w(out);
  header(w, Type::object, m.sequence);
  w.put(m.stamp);
  w.put(m.valid);
  w.put(m.p);
  w.put(m.rotation);
  return w.size();
}

Decode decode(std::span<const std::byte> in, StateMessage& m) noexcept {
  Reader r(in);
  const Decode d = check(in, kStateSize, Type::state, r, m.sequence);
  if (d != Decode::ok) return d;
  r.get(m.time);
  r.get(m.q);
  r.get(m.dq);
  r.get(m.wrench);
  r.get(m.hand);
  r.get(m.hand_closure);
  r.get(m.flags);
  r.get(m.dq_c);
  r.get(m.ddq_c);
  return Decode::ok;
}

Decode decode(std::span<const std::byte> in, CommandMessage& m) noexcept {
  Reader r(in);
  const Decode d = check(in, kCommandSize, Type::command, r, m.sequence);
  if (d != Decode::ok) return d;
  r.get(m.state_sequence);
  r.get(m.state_time);
  r.get(m.qdot);
  r.get(m.hand);
  r.get(m.flags);
  return Decode::ok;
}

Decode decode(std::span<const std::byte> in, ObjectMessage& m) noexcept {
  Reader r(in);
  const Decode d = check(in, kObjectSize, Type::object, r, m.sequence);
  if (d != Decode::ok) return d;
  r.get(m.stamp);
  r.get(m.valid);
  r.get(m.p);
  r.get(m.rotation);
  return Decode::ok;
}

}  // namespace baton::robot::udp
