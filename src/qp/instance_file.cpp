// Reader and writer of QP instance files: zlib's gzopen/gzread read gzip and plain text alike.

#include "baton/qp/instance_file.hpp"

#include <zlib.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string_view>
#include <system_error>

#include "baton/error.hpp"

namespace baton::qp {
namespace {

class Parser {
 public:
  Parser(const std::string& text, const std::string& name) : text_(text), name_(name) {}

  InstanceFile parse() {
    InstanceFile file;
    if (!next_line() || keyword() != "QPANCHORS") fail("expected the header 'QPANCHORS 1'");
    if (read_int("QPANCHORS") != 1) fail("unsupported format version");
    end_of_line();
    expect_line("family");
    file.family = std::string(word());
    end_of_line();
    expect_line("kind");
    file.kind = std::string(word());
    if (file.kind != "cold" && file.kind != "seq") fail("kind must be 'cold' or 'seq'");
    end_of_line();
    expect_line("dt");
    file.dt = read_double("dt");
    end_of_line();
    expect_line("count");
    const int count = read_int("count");
    if (count < 0) fail("negative count");
    end_of_line();
    // The count is the file's claim: instances are read one by one (never reserved), so a wrong
    // count ends at the file's end with a message, not in a huge allocation.
    for (int k = 0; k < count; ++k)
      file.instances.push_back(parse_instance(k));
    if (next_line()) fail("unexpected content after the last instance");
    return file;
  }

 private:
  Instance parse_instance(int k) {
    Instance inst;
    expect_line("inst");
    inst.index = read_int("inst");
    if (inst.index != k)
      fail("instance index " + std::to_string(inst.index) + ", expected " + std::to_string(k));
    Problem& p = inst.problem;
    expect_word("n");
    p.n = read_int("n");
    expect_word("m");
    p.m = read_int("m");
    expect_word("ne");
    p.ne = read_int("ne");
    expect_word("ni");
    p.ni = read_int("ni");
    if (p.n < 1 || p.m < 0 || p.ne < 0 || p.ni < 0) fail("invalid dimensions");
    end_of_line();
    const auto n = static_cast<std::size_t>(p.n);
    const auto m = static_cast<std::size_t>(p.m);
    const auto mg = static_cast<std::size_t>(p.ne + p.ni);
    inst.q = read_array("q", n);
    p.J = read_array("J", m * n);
    p.b = read_array("b", m);
    p.w = read_array("w", m);
    p.wq = read_array("wq", n);
    p.mu = read_array("mu", 1)[0];
    p.lb = read_array("lb", n);
    p.ub = read_array("ub", n);
    p.A = read_array("A", mg * n);
    p.lA = read_array("lA", mg);
    p.uA = read_array("uA", mg);
    inst.H = read_array("H", n * n);
    inst.g = read_array("g", n);
    inst.c = read_array("c", 1)[0];
    inst.xref = read_array("xref", n);
    inst.fref = read_array("fref", 1)[0];
    expect_line("end");
    end_of_line();
    return inst;
  }

  /// Advances to the next non-empty, non-comment line; false at end of text.
  bool next_line() {
    while (pos_ < text_.size()) {
      const std::size_t eol = text_.find('\n', pos_);
      const std::size_t end = eol == std::string::npos ? text_.size() : eol;
      line_begin_ = pos_;
      line_end_ = end;
      pos_ = end + (eol == std::string::npos ? 0 : 1);
      ++line_no_;
      cur_ = line_begin_;
      skip_space();
      if (cur_ < line_end_ && text_[cur_] != '#') return true;
    }
    return false;
  }

  void skip_space() {
    while (cur_ < line_end_ && (text_[cur_] == ' ' || text_[cur_] == '\t' || text_[cur_] == '\r'))
      ++cur_;
  }

  std::string_view word() {
    skip_space();
    const std::size_t b = cur_;
    while (cur_ < line_end_ && text_[cur_] != ' ' && text_[cur_] != '\t' && text_[cur_] != '\r')
      ++cur_;
    return std::string_view(text_).substr(b, cur_ - b);
  }

  std::string_view keyword() { return word(); }

  void expect_line(const char* kw) {
    if (!next_line()) fail(std::string("unexpected end of file, expected '") + kw + "'");
    const std::string_view w = word();
    if (w != kw) fail("expected '" + std::string(kw) + "', found '" + std::string(w) + "'");
  }

  void expect_word(const char* kw) {
    const std::string_view w = word();
    if (w != kw) fail("expected '" + std::string(kw) + "', found '" + std::string(w) + "'");
  }

  void end_of_line() {
    skip_space();
    if (cur_ < line_end_) fail("unexpected '" + std::string(word()) + "' at the end of the line");
  }

  double read_double(const char* what) {
    const std::string_view w = word();
    if (w.empty()) fail(std::string("missing number for '") + what + "'");
    const std::string s(w);
    char* end = nullptr;
    errno = 0;
    const double v = std::strtod(s.c_str(), &end);
    if (end != s.c_str() + s.size() || errno == ERANGE) {
      fail(std::string("invalid number '") + s + "' for '" + what + "'");
    }
    return v;
  }

  int read_int(const char* what) {
    const std::string_view w = word();
    if (w.empty()) fail(std::string("missing integer for '") + what + "'");
    const std::string s(w);
    char* end = nullptr;
    errno = 0;
    const long v = std::strtol(s.c_str(), &end, 10);
    if (end != s.c_str() + s.size() || errno == ERANGE || v < -1000000000L || v > 1000000000L) {
      fail(std::string("invalid integer '") + s + "' for '" + what + "'");
    }
    return static_cast<int>(v);
  }

  std::vector<double> read_array(const char* kw, std::size_t count) {
    expect_line(kw);
    std::vector<double> v;
    // At most as many numbers as the line has room for (a number and a space each).
    v.reserve(std::min(count, (line_end_ - cur_ + 1) / 2));
    for (;;) {
      skip_space();
      if (cur_ >= line_end_) break;
      if (v.size() == count) {
        std::string msg = quote(kw);
        msg += " has more than ";
        msg += std::to_string(count);
        msg += " numbers";
        fail(msg);
      }
      v.push_back(read_double(kw));
    }
    if (v.size() != count) {
      std::string msg = quote(kw);
      msg += " has ";
      msg += std::to_string(v.size());
      msg += " numbers, expected ";
      msg += std::to_string(count);
      fail(msg);
    }
    return v;
  }

  static std::string quote(const char* kw) {
    std::string q(1, '\'');
    q += kw;
    q += '\'';
    return q;
  }

  [[noreturn]] void fail(const std::string& what) const {
    throw Error(name_ + ":" + std::to_string(line_no_) + ": " + what);
  }

  const std::string& text_;
  const std::string& name_;
  std::size_t pos_ = 0;
  std::size_t line_begin_ = 0;
  std::size_t line_end_ = 0;
  std::size_t cur_ = 0;
  int line_no_ = 0;
};

}  // namespace

InstanceFile parse_instance_file(const std::string& text, const std::string& name) {
  return Parser(text, name).parse();
}

InstanceFile read_instance_file(const std::filesystem::path& path) {
  const std::string name = path.string();
  gzFile f = gzopen(name.c_str(), "rb");
  if (f == nullptr) throw Error(name + ": cannot open the QP instance file");
  std::string text;
  char buf[1 << 16];
  for (;;) {
    const int got = gzread(f, buf, sizeof buf);
    if (got < 0) {
      int err = 0;
      const char* msg = gzerror(f, &err);
      const std::string what = msg != nullptr ? msg : "read error";
      gzclose(f);
      throw Error(name + ": cannot read the QP instance file (" + what + ")");
    }
    if (got == 0) break;
    if (text.size() + static_cast<std::size_t>(got) > kMaxInstanceFileBytes) {
      gzclose(f);
      throw Error(name + ": larger than " + std::to_string(kMaxInstanceFileBytes >> 20) +
                  " MiB uncompressed (the limit of a QP instance file)");
    }
    text.append(buf, static_cast<std::size_t>(got));
  }
  gzclose(f);
  return parse_instance_file(text, name);
}

void complete_instance(Instance& instance) {
  const Problem& p = instance.problem;
  const auto n = static_cast<std::size_t>(p.n);
  instance.H.assign(n * n, 0.0);
  instance.g.assign(n, 0.0);
  instance.c = 0.0;
  for (std::size_t r = 0; r < static_cast<std::size_t>(p.m); ++r) {
    const double* j = p.J.data() + r * n;
    const double w = p.w[r];
    for (std::size_t a = 0; a < n; ++a) {
      for (std::size_t b = 0; b < n; ++b)
        instance.H[a * n + b] += w * j[a] * j[b];
      instance.g[a] -= w * j[a] * p.b[r];
    }
    instance.c += 0.5 * w * p.b[r] * p.b[r];
  }
  for (std::size_t a = 0; a < n; ++a)
    instance.H[a * n + a] += p.mu * p.wq[a];
  double f = instance.c;
  for (std::size_t a = 0; a < n; ++a) {
    double hx = 0.0;
    for (std::size_t b = 0; b < n; ++b)
      hx += instance.H[a * n + b] * instance.xref[b];
    f += instance.xref[a] * (0.5 * hx + instance.g[a]);
  }
  instance.fref = f;
}

namespace {

void append_array(std::string& out, const char* keyword, const std::vector<double>& values) {
  out += keyword;
  char buf[32];
  for (const double v : values) {
    std::snprintf(buf, sizeof buf, " %.17g", v);
    out += buf;
  }
  out += '\n';
}

}  // namespace

std::string format_instance_file(const InstanceFile& file,
                                 const std::vector<std::string>& comment) {
  std::string out = "QPANCHORS 1\n";
  for (const std::string& line : comment)
    out += "# " + line + "\n";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.17g", file.dt);
  out += "family " + file.family + "\nkind " + file.kind + "\ndt " + buf + "\ncount " +
         std::to_string(file.instances.size()) + "\n";
  for (std::size_t k = 0; k < file.instances.size(); ++k) {
    const Instance& inst = file.instances[k];
    const Problem& p = inst.problem;
    out += "inst " + std::to_string(k) + " n " + std::to_string(p.n) + " m " + std::to_string(p.m) +
           " ne " + std::to_string(p.ne) + " ni " + std::to_string(p.ni) + "\n";
    append_array(out, "q", inst.q);
    append_array(out, "J", p.J);
    append_array(out, "b", p.b);
    append_array(out, "w", p.w);
    append_array(out, "wq", p.wq);
    append_array(out, "mu", {p.mu});
    append_array(out, "lb", p.lb);
    append_array(out, "ub", p.ub);
    append_array(out, "A", p.A);
    append_array(out, "lA", p.lA);
    append_array(out, "uA", p.uA);
    append_array(out, "H", inst.H);
    append_array(out, "g", inst.g);
    append_array(out, "c", {inst.c});
    append_array(out, "xref", inst.xref);
    append_array(out, "fref", {inst.fref});
    out += "end\n";
  }
  return out;
}

void write_instance_file(const std::filesystem::path& path, const InstanceFile& file,
                         const std::vector<std::string>& comment) {
  const std::string text = format_instance_file(file, comment);
  const std::string name = path.string();
  std::filesystem::path temporary = path;
  temporary += ".tmp";
  const std::string tmp = temporary.string();
  const bool gzip = path.extension() == ".gz";
  bool ok = false;
  if (gzip) {
    gzFile f = gzopen(tmp.c_str(), "wb9");
    if (f != nullptr) {
      ok = gzwrite(f, text.data(), static_cast<unsigned>(text.size())) ==
           static_cast<int>(text.size());
      ok = gzclose(f) == Z_OK && ok;
    }
  } else {
    std::ofstream out(tmp, std::ios::binary);
    out.write(text.data(), static_cast<std::streamsize>(text.size()));
    out.close();
    ok = static_cast<bool>(out);
  }
  std::error_code ec;
  if (ok) std::filesystem::rename(temporary, path, ec);
  if (!ok || ec) {
    std::filesystem::remove(temporary, ec);
    throw Error(name + ": cannot write the QP instance file");
  }
}

}  // namespace baton::qp
