#include "baton/expr/plan.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <bit>
#include <cfloat>
#include <cmath>
#include <iterator>
#include <string>
#include <unordered_map>
#include <utility>

#include "baton/error.hpp"
#include "expr/node.hpp"
#include "expr/so3.hpp"

namespace baton::expr {

using detail::Instruction;
using detail::Node;
using detail::NodePtr;
using detail::Op;
using detail::Type;

namespace {

// Instruction opcodes: the node operations, plus fused forms chosen by pattern at compile.
enum Code : std::uint16_t {
  kFrameMulConstR = 200,   // F * C                        args (F)       aux0 = C (frame pool)
  kFrameMulConstL,         // C * F                        args (F)       aux0 = C
  kFrameMulRotJoint,       // F * frame(rot_axis(a, q))    args (F, q)    aux0 = a (vector pool)
  kFrameMulConstRotJoint,  // (F * C) * frame(rot_axis(a, q))  args (F, q)  aux0 = C, aux1 = a
  kFrameMulTransJoint,     // F * frame(d * a)             args (F, d)    aux0 = a (vector pool)
  kFrameMulInvL,           // inverse(F1) * F2             args (F1, F2)
  kRotMulInvL,             // inverse(R1) * R2             args (R1, R2)
  kRotInvMulVec,           // inverse(R) * v               args (R, v)
};

constexpr std::uint16_t code(Op op) {
  return static_cast<std::uint16_t>(op);
}

const char* type_name(int type) {
  switch (type) {
    case 0:
      return "scalar";
    case 1:
      return "vector";
    case 2:
      return "rotation";
    default:
      return "frame";
  }
}

const char* kind_name(VariableKind kind) {
  switch (kind) {
    case VariableKind::joint:
      return "joint";
    case VariableKind::feature:
      return "feature";
    default:
      return "time";
  }
}

using CMap = Eigen::Map<const Vector3>;
using MMap = Eigen::Map<Vector3>;

// 0, 1, 2 if a is exactly the unit x, y, z axis; −1 otherwise.
int unit_axis_index(const Vector3& a) {
  for (int i = 0; i < 3; ++i) {
    if (a == Vector3::Unit(i)) return i;
  }
  return -1;
}

// 3×3 · 3-vector, written out so that it is always inlined.
template <class V>
inline Vector3 mul(const Matrix3& A, const V& x) noexcept {
  return A.col(0) * x[0] + A.col(1) * x[1] + A.col(2) * x[2];
}

// B ← B · Rot(e_i, angle): only two columns change.
inline void rotate_columns(Matrix3& B, int i, double angle) noexcept {
  const double c = std::cos(angle), s = std::sin(angle);
  const int j = (i + 1) % 3, k = (i + 2) % 3;  // Rot(e_i) maps e_j → c e_j + s e_k
  const Vector3 bj = B.col(j), bk = B.col(k);
  B.col(j) = c * bj + s * bk;
  B.col(k) = c * bk - s * bj;
}

}  // namespace

// --- PlanBuilder --------------------------------------------------------------------------------

PlanBuilder::PlanBuilder(std::vector<ScalarExpr> variables) : variables_(std::move(variables)) {
  for (std::size_t i = 0; i < variables_.size(); ++i) {
    const Node& n = *variables_[i].node();
    if (n.op != Op::variable) {
      throw Error("PlanBuilder: column " + std::to_string(i) +
                  " is not a variable leaf (made by variable(name, kind))");
    }
    for (std::size_t j = 0; j < i; ++j) {
      if (variables_[j].node() == variables_[i].node()) {
        throw Error("PlanBuilder: variable '" + n.name + "' is listed twice (columns " +
                    std::to_string(j) + " and " + std::to_string(i) + ")");
      }
    }
  }
}

Output<double> PlanBuilder::add(const ScalarExpr& e) {
  outputs_.push_back(e.node());
  return {static_cast<int>(outputs_.size()) - 1};
}
Output<Vector3> PlanBuilder::add(const VectorExpr& e) {
  outputs_.push_back(e.node());
  return {static_cast<int>(outputs_.size()) - 1};
}
Output<Matrix3> PlanBuilder::add(const RotationExpr& e) {
  outputs_.push_back(e.node());
  return {static_cast<int>(outputs_.size()) - 1};
}
Output<Frame> PlanBuilder::add(const FrameExpr& e) {
  outputs_.push_back(e.node());
  return {static_cast<int>(outputs_.size()) - 1};
}

// --- the compiler -------------------------------------------------------------------------------

struct Compiler {
  struct Info {
    int uses = 0;
    bool constant = false;  // no variable and no input below
    bool lowered = false;
    int value = -1;  // index in the pool of the node's type
    int dout = 0;    // derivative block
    int instr = -1;  // its per-cycle instruction (index in cycle_), or -1
    std::vector<int> cols;
  };

  Plan& plan;
  std::unordered_map<const Node*, Info> info;
  std::unordered_map<const Node*, int> column_of;
  std::vector<Instruction> setup;
  std::vector<std::vector<int>> deps;  // per cycle_ instruction: the cycle_ instructions it reads

  explicit Compiler(Plan& p) : plan(p) {}

  // Pass 1: uses and constness.
  void count(const Node* n) {
    auto [it, inserted] = info.try_emplace(n);
    Info& i = it->second;
    ++i.uses;
    if (!inserted) return;
    bool constant = n->op != Op::variable && n->op != Op::input;
    for (int k = 0; k < n->nargs; ++k) {
      count(n->args[static_cast<std::size_t>(k)].get());
      constant = constant && info.at(n->args[static_cast<std::size_t>(k)].get()).constant;
    }
    i.constant = constant;
  }

  Info& at(const Node* n) { return info.at(n); }
  Info& at(const NodePtr& n) { return info.at(n.get()); }

  int new_value(Type t) {
    switch (t) {
      case Type::scalar:
        plan.s_.push_back(0.0);
        return static_cast<int>(plan.s_.size()) - 1;
      case Type::vector:
        plan.v_.push_back(Vector3::Zero());
        return static_cast<int>(plan.v_.size()) - 1;
      case Type::rotation:
        plan.r_.push_back(Matrix3::Identity());
        return static_cast<int>(plan.r_.size()) - 1;
      default:
        plan.f_.push_back(Frame{});
        return static_cast<int>(plan.f_.size()) - 1;
    }
  }

  int new_vector_constant(const Vector3& v) {
    plan.v_.push_back(v);
    return static_cast<int>(plan.v_.size()) - 1;
  }

  int new_block(int size) {
    const int off = static_cast<int>(plan.d_.size());
    plan.d_.resize(plan.d_.size() + static_cast<std::size_t>(size), 0.0);
    return off;
  }

  void lower_leaf(const Node* n, Info& i) {
    switch (n->op) {
      case Op::constant:
        i.value = new_value(n->type);
        switch (n->type) {
          case Type::scalar:
            plan.s_[static_cast<std::size_t>(i.value)] = n->s;
            break;
          case Type::vector:
            plan.v_[static_cast<std::size_t>(i.value)] = n->v;
            break;
          case Type::rotation:
            plan.r_[static_cast<std::size_t>(i.value)] = n->m;
            break;
          case Type::frame:
            plan.f_[static_cast<std::size_t>(i.value)] = Frame{n->m, n->v};
            break;
        }
        return;
      case Op::variable: {
        const auto it = column_of.find(n);
        if (it == column_of.end()) {
          throw Error("PlanBuilder::compile: an output depends on variable '" + n->name + "' (" +
                      kind_name(n->kind) + "), which is not one of the plan's variable columns");
        }
        i.value = plan.var_slot_[static_cast<std::size_t>(it->second)];
        i.dout = 6 + it->second;  // its "one" block
        i.cols = {it->second};
        return;
      }
      default: {  // input
        const int type = static_cast<int>(n->type);
        for (const auto& in : plan.inputs_) {
          if (in.name == n->name) {
            if (in.type != type) {
              throw Error("PlanBuilder::compile: input '" + n->name + "' is used as a " +
                          type_name(in.type) + " and as a " + type_name(type));
            }
            i.value = in.value;
            return;
          }
        }
        i.value = new_value(n->type);
        plan.inputs_.push_back({n->name, type, i.value});
        return;
      }
    }
  }

  static bool is_joint_rot(const Node* y, Compiler& c) {
    if (y->op != Op::frame_r) return false;
    const Node* r = y->args[0].get();
    return c.at(y).uses == 1 && r->op == Op::rot_axis_const && c.at(r).uses == 1;
  }

  static bool is_joint_trans(const Node* y, Compiler& c) {
    if (y->op != Op::frame_p) return false;
    const Node* m = y->args[0].get();
    return c.at(y).uses == 1 && m->op == Op::smulv && c.at(m).uses == 1 &&
           c.at(m->args[1]).constant;
  }

  const Info& lower(const Node* n) {
    Info& i = at(n);
    if (i.lowered) return i;
    if (n->op == Op::constant || n->op == Op::variable || n->op == Op::input) {
      lower_leaf(n, i);
      i.lowered = true;
      return i;
    }

    Instruction in;
    std::array<const Node*, 3> value_args{};  // operands whose value index goes to arg[]
    int nvalue = 0;
    std::array<const Node*, 3> dargs{};  // operands whose derivative blocks go to the column map
    int nd = 0;

    auto generic = [&] {
      in.op = code(n->op);
      for (int k = 0; k < n->nargs; ++k) {
        value_args[static_cast<std::size_t>(k)] = n->args[static_cast<std::size_t>(k)].get();
        dargs[static_cast<std::size_t>(k)] = value_args[static_cast<std::size_t>(k)];
      }
      nvalue = nd = n->nargs;
    };

    if (n->op == Op::frame_mul && !i.constant) {
      const Node* a = n->args[0].get();
      const Node* b = n->args[1].get();
      if (at(b).constant) {
        in.op = kFrameMulConstR;
        in.aux[0] = lower(b).value;
        value_args[0] = dargs[0] = a;
        nvalue = nd = 1;
      } else if (is_joint_rot(b, *this)) {
        const Node* rot = b->args[0].get();
        const Node* q = rot->args[0].get();
        const bool fuse =
            a->op == Op::frame_mul && at(a).uses == 1 && !at(a).constant && at(a->args[1]).constant;
        if (fuse) {
          in.op = kFrameMulConstRotJoint;
          in.aux[0] = lower(a->args[1].get()).value;
          value_args[0] = dargs[0] = a->args[0].get();
        } else {
          in.op = kFrameMulRotJoint;
          value_args[0] = dargs[0] = a;
        }
        in.aux[fuse ? 1 : 0] = new_vector_constant(rot->v);
        in.axis = unit_axis_index(rot->v);
        value_args[1] = dargs[1] = q;
        nvalue = nd = 2;
      } else if (is_joint_trans(b, *this)) {
        const Node* m = b->args[0].get();
        in.op = kFrameMulTransJoint;
        in.aux[0] = lower(m->args[1].get()).value;
        value_args[0] = dargs[0] = a;
        value_args[1] = dargs[1] = m->args[0].get();
        nvalue = nd = 2;
      } else if (a->op == Op::frame_inv && at(a).uses == 1) {
        in.op = kFrameMulInvL;
        value_args[0] = dargs[0] = a->args[0].get();
        value_args[1] = dargs[1] = b;
        nvalue = nd = 2;
      } else if (at(a).constant) {
        in.op = kFrameMulConstL;
        in.aux[0] = lower(a).value;
        value_args[0] = dargs[0] = b;
        nvalue = nd = 1;
      } else {
        generic();
      }
    } else if ((n->op == Op::rot_mul || n->op == Op::rot_mul_vec) && !i.constant &&
               n->args[0]->op == Op::rot_inv && at(n->args[0]).uses == 1) {
      in.op = n->op == Op::rot_mul ? kRotMulInvL : kRotInvMulVec;
      value_args[0] = dargs[0] = n->args[0]->args[0].get();
      value_args[1] = dargs[1] = n->args[1].get();
      nvalue = nd = 2;
    } else {
      generic();
    }

    // Payloads of generic nodes.
    if (in.op == code(Op::coord) || in.op == code(Op::rot_col)) in.aux[0] = n->index;
    if (in.op == code(Op::rot_axis_const)) in.aux[0] = new_vector_constant(n->v);
    if (in.op == code(Op::smooth_conditional)) {
      plan.s_.push_back(n->s);
      in.aux[0] = static_cast<int>(plan.s_.size()) - 1;
    }

    std::array<const Info*, 3> dinfo{};
    for (int k = 0; k < nvalue; ++k) {
      const Info& a = lower(value_args[static_cast<std::size_t>(k)]);
      in.arg[k] = a.value;
    }
    std::vector<int> cols;
    for (int k = 0; k < nd; ++k) {
      dinfo[static_cast<std::size_t>(k)] = &at(dargs[static_cast<std::size_t>(k)]);
      std::vector<int> merged;
      const auto& c = dinfo[static_cast<std::size_t>(k)]->cols;
      std::set_union(cols.begin(), cols.end(), c.begin(), c.end(), std::back_inserter(merged));
      cols = std::move(merged);
    }

    Info& self = at(n);  // (stable reference; re-fetched for clarity)
    self.value = new_value(n->type);
    const int rows = detail::rows_of(n->type);
    self.cols = cols;
    self.dout = new_block(rows * static_cast<int>(cols.size()));
    in.out = self.value;
    in.dout = self.dout;
    in.ncols = static_cast<int>(cols.size());
    in.nops = static_cast<std::uint16_t>(nd);
    in.cmap = static_cast<int>(plan.cmap_.size());
    for (int col : cols) {
      for (int k = 0; k < nd; ++k) {
        const Info& a = *dinfo[static_cast<std::size_t>(k)];
        const int arows = detail::rows_of(dargs[static_cast<std::size_t>(k)]->type);
        const auto pos = std::lower_bound(a.cols.begin(), a.cols.end(), col);
        const int off = (pos != a.cols.end() && *pos == col)
                            ? a.dout + arows * static_cast<int>(pos - a.cols.begin())
                            : 0;  // the zero block
        plan.cmap_.push_back(off);
      }
    }
    if (self.constant) {
      setup.push_back(in);
    } else {
      std::vector<int> reads;
      for (int k = 0; k < nvalue; ++k) {
        const int j = at(value_args[static_cast<std::size_t>(k)]).instr;
        if (j >= 0) reads.push_back(j);
      }
      self.instr = static_cast<int>(plan.cycle_.size());
      plan.cycle_.push_back(in);
      deps.push_back(std::move(reads));
    }
    self.lowered = true;
    return self;
  }
};

Plan PlanBuilder::compile() const {
  Plan plan;
  Compiler c(plan);
  const int n = static_cast<int>(variables_.size());
  // Arena: 6 zeros (the zero block), then one "1" per column (the variables' derivatives).
  plan.d_.assign(6 + static_cast<std::size_t>(n), 0.0);
  for (int j = 0; j < n; ++j) {
    const Node& v = *variables_[static_cast<std::size_t>(j)].node();
    plan.d_[6 + static_cast<std::size_t>(j)] = 1.0;
    plan.variable_names_.push_back(v.name);
    plan.variable_kinds_.push_back(v.kind);
    plan.variable_nodes_.push_back(variables_[static_cast<std::size_t>(j)].node());
    plan.s_.push_back(0.0);
    plan.var_slot_.push_back(static_cast<int>(plan.s_.size()) - 1);
    c.column_of.emplace(&v, j);
  }
  for (const auto& o : outputs_)
    c.count(o.get());
  for (const auto& o : outputs_) {
    const Compiler::Info& i = c.lower(o.get());
    detail::OutputSlot slot;
    slot.type = static_cast<int>(o->type);
    slot.value = i.value;
    slot.rows = detail::rows_of(o->type);
    slot.dnode = i.dout;
    slot.ncols = static_cast<int>(i.cols.size());
    slot.cols = static_cast<int>(plan.columns_.size());
    plan.columns_.insert(plan.columns_.end(), i.cols.begin(), i.cols.end());
    if (slot.ncols == n) {
      slot.jac = i.dout;  // depends on every column, in order: the node's block is the Jacobian
    } else {
      slot.jac = c.new_block(slot.rows * n);
    }
    plan.outs_.push_back(slot);
  }
  // Per output, the mask of the cycle instructions it depends on (cycle_ is in dependency order).
  const std::size_t ni = plan.cycle_.size();
  const std::size_t words = (ni + 63) / 64;
  std::vector<std::uint64_t> mask(ni * words, 0);
  for (std::size_t i = 0; i < ni; ++i) {
    std::uint64_t* m = mask.data() + i * words;
    m[i / 64] |= std::uint64_t{1} << (i % 64);
    for (const int j : c.deps[i]) {
      const std::uint64_t* mj = mask.data() + static_cast<std::size_t>(j) * words;
      for (std::size_t k = 0; k < words; ++k)
        m[k] |= mj[k];
    }
  }
  plan.words_ = static_cast<int>(words);
  plan.need_.assign(words, 0);
  plan.out_mask_.assign(outputs_.size() * words, 0);
  for (std::size_t o = 0; o < outputs_.size(); ++o) {
    const int i = c.at(outputs_[o]).instr;
    if (i < 0) continue;  // a leaf or a folded constant: nothing to run
    std::copy_n(mask.data() + static_cast<std::size_t>(i) * words, words,
                plan.out_mask_.data() + o * words);
  }
  plan.num_constant_instructions_ = static_cast<int>(c.setup.size());
  plan.run(c.setup);  // constant folding: evaluated once, here
  return plan;
}

// --- Plan ---------------------------------------------------------------------------------------

int Plan::column(const ScalarExpr& variable) const noexcept {
  for (std::size_t j = 0; j < variable_nodes_.size(); ++j) {
    if (variable_nodes_[j] == variable.node()) return static_cast<int>(j);
  }
  return -1;
}

int Plan::find_input(std::string_view name, int type, const char* what) const {
  for (const auto& in : inputs_) {
    if (in.name == name) {
      if (in.type != type) {
        throw Error(std::string("Plan::") + what + ": input '" + std::string(name) + "' is a " +
                    type_name(in.type) + ", not a " + type_name(type));
      }
      return in.value;
    }
  }
  throw Error(std::string("Plan::") + what + ": the plan has no input '" + std::string(name) + "'");
}

Input<double> Plan::input_scalar(std::string_view name) const {
  return {find_input(name, 0, "input_scalar")};
}
Input<Vector3> Plan::input_vector(std::string_view name) const {
  return {find_input(name, 1, "input_vector")};
}
Input<Matrix3> Plan::input_rotation(std::string_view name) const {
  return {find_input(name, 2, "input_rotation")};
}
Input<Frame> Plan::input_frame(std::string_view name) const {
  return {find_input(name, 3, "input_frame")};
}

bool Plan::has_input(std::string_view name) const noexcept {
  for (const auto& in : inputs_) {
    if (in.name == name) return true;
  }
  return false;
}

void Plan::set_variables(const Eigen::Ref<const Eigen::VectorXd>& values) noexcept {
  const std::size_t n = var_slot_.size();
  for (std::size_t j = 0; j < n; ++j) {
    s_[static_cast<std::size_t>(var_slot_[j])] = values[static_cast<Eigen::Index>(j)];
  }
}

void Plan::copy_jacobian(const detail::OutputSlot& o) noexcept {
  if (o.ncols == num_variables()) return;  // Jacobian is the node's own block
  double* d = d_.data();
  const int* cols = columns_.data() + o.cols;
  for (int k = 0; k < o.ncols; ++k) {
    const double* src = d + o.dnode + k * o.rows;
    double* dst = d + o.jac + cols[k] * o.rows;
    for (int r = 0; r < o.rows; ++r)
      dst[r] = src[r];
  }
}

void Plan::evaluate() noexcept {
  run(cycle_);
  executed_ += cycle_.size();
  for (const auto& o : outs_)
    copy_jacobian(o);
}

int Plan::select(const OutputSet& set) noexcept {
  std::fill(need_.begin(), need_.end(), std::uint64_t{0});
  const std::size_t words = static_cast<std::size_t>(words_);
  for (std::size_t w = 0; w < set.bits_.size(); ++w) {
    std::uint64_t bits = set.bits_[w];
    while (bits != 0) {
      const std::size_t o = 64 * w + static_cast<std::size_t>(std::countr_zero(bits));
      bits &= bits - 1;
      const std::uint64_t* m = out_mask_.data() + o * words;
      for (std::size_t k = 0; k < words; ++k)
        need_[k] |= m[k];
    }
  }
  int count = 0;
  for (const std::uint64_t word : need_)
    count += std::popcount(word);
  return count;
}

void Plan::evaluate(const OutputSet& set) noexcept {
  executed_ += static_cast<std::uint64_t>(select(set));
  run_selected<true>();
  for (std::size_t w = 0; w < set.bits_.size(); ++w) {
    std::uint64_t bits = set.bits_[w];
    while (bits != 0) {
      const std::size_t o = 64 * w + static_cast<std::size_t>(std::countr_zero(bits));
      bits &= bits - 1;
      copy_jacobian(outs_[o]);
    }
  }
}

void Plan::evaluate_values(const OutputSet& set) noexcept {
  executed_ += static_cast<std::uint64_t>(select(set));
  run_selected<false>();
}

OutputSet Plan::output_set() const {
  OutputSet set;
  set.capacity_ = num_outputs();
  set.bits_.assign((outs_.size() + 63) / 64, 0);
  return set;
}

int Plan::num_instructions(const OutputSet& set) const noexcept {
  // (select() without the scratch: a setup-time helper)
  int count = 0;
  const std::size_t words = static_cast<std::size_t>(words_);
  for (std::size_t k = 0; k < words; ++k) {
    std::uint64_t word = 0;
    for (std::size_t o = 0; o < outs_.size(); ++o) {
      if ((set.bits_[o / 64] >> (o % 64)) & 1U) word |= out_mask_[o * words + k];
    }
    count += std::popcount(word);
  }
  return count;
}

// --- OutputSet ----------------------------------------------------------------------------------

void OutputSet::clear() noexcept {
  std::fill(bits_.begin(), bits_.end(), std::uint64_t{0});
}

void OutputSet::insert_all() noexcept {
  for (int o = 0; o < capacity_; ++o)
    bits_[word(o)] |= bit(o);
}

int OutputSet::count() const noexcept {
  int n = 0;
  for (const std::uint64_t word : bits_)
    n += std::popcount(word);
  return n;
}

namespace {

// The plan's storage, as seen by one instruction.
struct Pools {
  double* s;
  Vector3* v;
  Matrix3* r;
  Frame* f;
  double* d;
  const std::int32_t* cmap;
};

// One instruction: its value and, if kDerivatives, its derivative block.
template <bool kDerivatives>
[[gnu::always_inline]] inline void execute(const Instruction& in, const Pools& p) noexcept {
  double* const s = p.s;
  Vector3* const v = p.v;
  Matrix3* const r = p.r;
  Frame* const f = p.f;
  double* const d = p.d;
  {
    const int nc = kDerivatives ? in.ncols : 0;
    const std::int32_t* c = p.cmap + in.cmap;
    double* o = d + in.dout;
    const int* a = in.arg;
    switch (in.op) {
      // ---------------------------------------------------------------- scalar
      case code(Op::add): {
        s[in.out] = s[a[0]] + s[a[1]];
        for (int k = 0; k < nc; ++k)
          o[k] = d[c[2 * k]] + d[c[2 * k + 1]];
        break;
      }
      case code(Op::sub): {
        s[in.out] = s[a[0]] - s[a[1]];
        for (int k = 0; k < nc; ++k)
          o[k] = d[c[2 * k]] - d[c[2 * k + 1]];
        break;
      }
      case code(Op::mul): {
        const double x = s[a[0]], y = s[a[1]];
        s[in.out] = x * y;
        for (int k = 0; k < nc; ++k)
          o[k] = d[c[2 * k]] * y + x * d[c[2 * k + 1]];
        break;
      }
      case code(Op::div): {
        const double x = s[a[0]], y = s[a[1]];
        const double q = x / y;
        s[in.out] = q;
        for (int k = 0; k < nc; ++k)
          o[k] = (d[c[2 * k]] - q * d[c[2 * k + 1]]) / y;
        break;
      }
      case code(Op::atan2): {
        const double y = s[a[0]], x = s[a[1]];
        s[in.out] = std::atan2(y, x);
        const double r2 = x * x + y * y;
        const double gy = r2 > 0.0 ? x / r2 : 0.0, gx = r2 > 0.0 ? -y / r2 : 0.0;
        for (int k = 0; k < nc; ++k)
          o[k] = gy * d[c[2 * k]] + gx * d[c[2 * k + 1]];
        break;
      }
      case code(Op::min):
      case code(Op::max): {
        const double x = s[a[0]], y = s[a[1]];
        const bool first = in.op == code(Op::min) ? !(y < x) : !(y > x);
        s[in.out] = first ? x : y;
        const int j = first ? 0 : 1;
        for (int k = 0; k < nc; ++k)
          o[k] = d[c[2 * k + j]];
        break;
      }
      case code(Op::neg):
      case code(Op::sin):
      case code(Op::cos):
      case code(Op::tan):
      case code(Op::asin):
      case code(Op::acos):
      case code(Op::exp):
      case code(Op::log):
      case code(Op::sqrt):
      case code(Op::abs):
      case code(Op::square): {
        const double x = s[a[0]];
        double val, g;
        switch (static_cast<Op>(in.op)) {
          case Op::neg:
            val = -x, g = -1.0;
            break;
          case Op::sin:
            val = std::sin(x), g = std::cos(x);
            break;
          case Op::cos:
            val = std::cos(x), g = -std::sin(x);
            break;
          case Op::tan:
            val = std::tan(x), g = 1.0 + val * val;
            break;
          case Op::asin:
          case Op::acos: {
            const double xc = std::clamp(x, -1.0, 1.0);
            const double e = 1.0 - x * x;
            g = e > 0.0 ? 1.0 / std::sqrt(e) : 0.0;
            if (in.op == code(Op::asin)) {
              val = std::asin(xc);
            } else {
              val = std::acos(xc), g = -g;
            }
            break;
          }
          case Op::exp:
            val = std::exp(x), g = val;
            break;
          case Op::log:
            val = std::log(std::max(x, DBL_MIN));
            g = x >= DBL_MIN ? 1.0 / x : 0.0;
            break;
          case Op::sqrt:
            val = x > 0.0 ? std::sqrt(x) : 0.0;
            g = x > 0.0 ? 0.5 / val : 0.0;
            break;
          case Op::abs:
            val = std::abs(x), g = x > 0.0 ? 1.0 : (x < 0.0 ? -1.0 : 0.0);
            break;
          default:
            val = x * x, g = 2.0 * x;
            break;  // square
        }
        s[in.out] = val;
        for (int k = 0; k < nc; ++k)
          o[k] = g * d[c[k]];
        break;
      }
      case code(Op::clamp): {
        const double x = s[a[0]], lo = s[a[1]], hi = s[a[2]];
        const int j = x < lo ? 1 : (x > hi ? 2 : 0);
        s[in.out] = s[a[j]];
        for (int k = 0; k < nc; ++k)
          o[k] = d[c[3 * k + j]];
        break;
      }
      case code(Op::conditional): {
        const int j = s[a[0]] >= 0.0 ? 1 : 2;
        s[in.out] = s[a[j]];
        for (int k = 0; k < nc; ++k)
          o[k] = d[c[3 * k + j]];
        break;
      }
      case code(Op::smooth_conditional): {
        const double w = s[in.aux[0]];
        const double x = s[a[0]], ya = s[a[1]], yb = s[a[2]];
        const double tau = std::clamp(x / w + 0.5, 0.0, 1.0);
        const double wt = tau * tau * (3.0 - 2.0 * tau);
        const double dw = (tau > 0.0 && tau < 1.0) ? 6.0 * tau * (1.0 - tau) / w : 0.0;
        s[in.out] = wt * ya + (1.0 - wt) * yb;
        const double gc = dw * (ya - yb);
        for (int k = 0; k < nc; ++k) {
          o[k] = gc * d[c[3 * k]] + wt * d[c[3 * k + 1]] + (1.0 - wt) * d[c[3 * k + 2]];
        }
        break;
      }
      case code(Op::min_jerk): {
        const double t = s[a[0]], t0 = s[a[1]], dur = s[a[2]];
        double val = 0.0, gt = 0.0, gd = 0.0;
        if (!(dur > 0.0)) {
          val = t >= t0 ? 1.0 : 0.0;
        } else {
          const double tau = (t - t0) / dur;
          if (tau >= 1.0) {
            val = 1.0;
          } else if (tau > 0.0) {
            const double t2 = tau * tau;
            val = t2 * tau * (10.0 + tau * (-15.0 + 6.0 * tau));
            const double ds = 30.0 * t2 * (1.0 - tau) * (1.0 - tau);
            gt = ds / dur;         // ∂s/∂t = −∂s/∂t0
            gd = -ds * tau / dur;  // ∂s/∂duration
          }
        }
        s[in.out] = val;
        for (int k = 0; k < nc; ++k) {
          o[k] = gt * (d[c[3 * k]] - d[c[3 * k + 1]]) + gd * d[c[3 * k + 2]];
        }
        break;
      }
      case code(Op::dot): {
        const Vector3& x = v[a[0]];
        const Vector3& y = v[a[1]];
        s[in.out] = x.dot(y);
        for (int k = 0; k < nc; ++k)
          o[k] = CMap(d + c[2 * k]).dot(y) + x.dot(CMap(d + c[2 * k + 1]));
        break;
      }
      case code(Op::norm): {
        const Vector3& x = v[a[0]];
        const double nn = x.norm();
        s[in.out] = nn;
        const Vector3 g = nn > 0.0 ? Vector3(x / nn) : Vector3(Vector3::Zero());
        for (int k = 0; k < nc; ++k)
          o[k] = g.dot(CMap(d + c[k]));
        break;
      }
      case code(Op::coord): {
        const int i = in.aux[0];
        s[in.out] = v[a[0]][i];
        for (int k = 0; k < nc; ++k)
          o[k] = d[c[k] + i];
        break;
      }
      // ---------------------------------------------------------------- vector
      case code(Op::vadd): {
        v[in.out] = v[a[0]] + v[a[1]];
        for (int k = 0; k < nc; ++k)
          MMap(o + 3 * k) = CMap(d + c[2 * k]) + CMap(d + c[2 * k + 1]);
        break;
      }
      case code(Op::vsub): {
        v[in.out] = v[a[0]] - v[a[1]];
        for (int k = 0; k < nc; ++k)
          MMap(o + 3 * k) = CMap(d + c[2 * k]) - CMap(d + c[2 * k + 1]);
        break;
      }
      case code(Op::vneg): {
        v[in.out] = -v[a[0]];
        for (int k = 0; k < nc; ++k)
          MMap(o + 3 * k) = -CMap(d + c[k]);
        break;
      }
      case code(Op::smulv): {
        const double x = s[a[0]];
        const Vector3 y = v[a[1]];
        v[in.out] = x * y;
        for (int k = 0; k < nc; ++k) {
          MMap(o + 3 * k) = d[c[2 * k]] * y + x * CMap(d + c[2 * k + 1]);
        }
        break;
      }
      case code(Op::vdivs): {
        const double y = s[a[1]];
        const Vector3 u = v[a[0]] / y;
        v[in.out] = u;
        for (int k = 0; k < nc; ++k) {
          MMap(o + 3 * k) = (CMap(d + c[2 * k]) - d[c[2 * k + 1]] * u) / y;
        }
        break;
      }
      case code(Op::cross): {
        const Vector3 x = v[a[0]], y = v[a[1]];
        v[in.out] = x.cross(y);
        for (int k = 0; k < nc; ++k) {
          MMap(o + 3 * k) = CMap(d + c[2 * k]).cross(y) + x.cross(CMap(d + c[2 * k + 1]));
        }
        break;
      }
      case code(Op::normalized): {
        const Vector3 x = v[a[0]];
        const double nn = x.norm();
        if (nn > 0.0) {
          const Vector3 u = x / nn;
          v[in.out] = u;
          for (int k = 0; k < nc; ++k) {
            const CMap dx(d + c[k]);
            MMap(o + 3 * k) = (dx - u * u.dot(dx)) / nn;
          }
        } else {
          v[in.out].setZero();
          for (int k = 0; k < 3 * nc; ++k)
            o[k] = 0.0;
        }
        break;
      }
      case code(Op::make_vector): {
        v[in.out] = Vector3(s[a[0]], s[a[1]], s[a[2]]);
        for (int k = 0; k < nc; ++k) {
          o[3 * k] = d[c[3 * k]];
          o[3 * k + 1] = d[c[3 * k + 1]];
          o[3 * k + 2] = d[c[3 * k + 2]];
        }
        break;
      }
      case code(Op::lerp): {
        const Vector3 x = v[a[0]], y = v[a[1]];
        const double t = s[a[2]];
        const Vector3 diff = y - x;
        v[in.out] = x + t * diff;
        for (int k = 0; k < nc; ++k) {
          const CMap dx(d + c[3 * k]), dy(d + c[3 * k + 1]);
          MMap(o + 3 * k) = (1.0 - t) * dx + t * dy + d[c[3 * k + 2]] * diff;
        }
        break;
      }
      case code(Op::rot_mul_vec): {
        const Matrix3 R = r[a[0]];
        const Vector3 w = mul(R, v[a[1]]);
        v[in.out] = w;
        for (int k = 0; k < nc; ++k) {
          MMap(o + 3 * k) = CMap(d + c[2 * k]).cross(w) + mul(R, CMap(d + c[2 * k + 1]));
        }
        break;
      }
      case code(Op::rot_col): {
        const Vector3 col = r[a[0]].col(in.aux[0]);
        v[in.out] = col;
        for (int k = 0; k < nc; ++k)
          MMap(o + 3 * k) = CMap(d + c[k]).cross(col);
        break;
      }
      case code(Op::rot_log): {
        const Vector3 phi = detail::so3_log(r[a[0]]);
        v[in.out] = phi;
        if (nc > 0) {
          const Matrix3 J = detail::so3_left_jacobian_inverse(phi);
          for (int k = 0; k < nc; ++k)
            MMap(o + 3 * k) = mul(J, CMap(d + c[k]));
        }
        break;
      }
      case code(Op::origin): {
        v[in.out] = f[a[0]].p;
        for (int k = 0; k < nc; ++k)
          MMap(o + 3 * k) = CMap(d + c[k]);
        break;
      }
      case code(Op::frame_mul_point): {
        const Frame& F = f[a[0]];
        const Vector3 w = mul(F.R, v[a[1]]);
        v[in.out] = w + F.p;
        for (int k = 0; k < nc; ++k) {
          const double* df = d + c[2 * k];
          MMap(o + 3 * k) = CMap(df) + CMap(df + 3).cross(w) + mul(F.R, CMap(d + c[2 * k + 1]));
        }
        break;
      }
      // ---------------------------------------------------------------- rotation
      case code(Op::rot_mul): {
        const Matrix3 A = r[a[0]];
        r[in.out].noalias() = A.lazyProduct(r[a[1]]);
        for (int k = 0; k < nc; ++k) {
          MMap(o + 3 * k) = CMap(d + c[2 * k]) + mul(A, CMap(d + c[2 * k + 1]));
        }
        break;
      }
      case code(Op::rot_inv): {
        const Matrix3 Rt = r[a[0]].transpose();
        r[in.out] = Rt;
        for (int k = 0; k < nc; ++k)
          MMap(o + 3 * k) = -mul(Rt, CMap(d + c[k]));
        break;
      }
      case code(Op::rot_axis_const): {
        const Vector3 axis = v[in.aux[0]];
        r[in.out] = detail::axis_angle(axis, s[a[0]]);
        for (int k = 0; k < nc; ++k)
          MMap(o + 3 * k) = d[c[k]] * axis;
        break;
      }
      case code(Op::rot_exp): {
        const Vector3 phi = v[a[0]];
        r[in.out] = detail::so3_exp(phi);
        if (nc > 0) {
          const Matrix3 J = detail::so3_left_jacobian(phi);
          for (int k = 0; k < nc; ++k)
            MMap(o + 3 * k) = mul(J, CMap(d + c[k]));
        }
        break;
      }
      case code(Op::rotation_of): {
        r[in.out] = f[a[0]].R;
        for (int k = 0; k < nc; ++k)
          MMap(o + 3 * k) = CMap(d + c[k] + 3);
        break;
      }
      // ---------------------------------------------------------------- frame
      case code(Op::frame_mul): {
        const Frame A = f[a[0]];
        const Frame& B = f[a[1]];
        const Vector3 w = mul(A.R, B.p);
        Frame& out = f[in.out];
        out.R.noalias() = A.R.lazyProduct(B.R);
        out.p = w + A.p;
        for (int k = 0; k < nc; ++k) {
          const double* da = d + c[2 * k];
          const double* db = d + c[2 * k + 1];
          MMap(o + 6 * k) = CMap(da) + CMap(da + 3).cross(w) + mul(A.R, CMap(db));
          MMap(o + 6 * k + 3) = CMap(da + 3) + mul(A.R, CMap(db + 3));
        }
        break;
      }
      case code(Op::frame_inv): {
        const Frame A = f[a[0]];
        const Matrix3 Rt = A.R.transpose();
        f[in.out].R = Rt;
        f[in.out].p = -mul(Rt, A.p);
        for (int k = 0; k < nc; ++k) {
          const double* da = d + c[k];
          const CMap w(da + 3);
          MMap(o + 6 * k) = mul(Rt, Vector3(w.cross(A.p) - CMap(da)));
          MMap(o + 6 * k + 3) = -mul(Rt, w);
        }
        break;
      }
      case code(Op::frame_rp): {
        f[in.out].R = r[a[0]];
        f[in.out].p = v[a[1]];
        for (int k = 0; k < nc; ++k) {
          MMap(o + 6 * k) = CMap(d + c[2 * k + 1]);
          MMap(o + 6 * k + 3) = CMap(d + c[2 * k]);
        }
        break;
      }
      case code(Op::frame_r): {
        f[in.out].R = r[a[0]];
        f[in.out].p.setZero();
        for (int k = 0; k < nc; ++k) {
          MMap(o + 6 * k).setZero();
          MMap(o + 6 * k + 3) = CMap(d + c[k]);
        }
        break;
      }
      case code(Op::frame_p): {
        f[in.out].R.setIdentity();
        f[in.out].p = v[a[0]];
        for (int k = 0; k < nc; ++k) {
          MMap(o + 6 * k) = CMap(d + c[k]);
          MMap(o + 6 * k + 3).setZero();
        }
        break;
      }
      // ---------------------------------------------------------------- fused frame forms
      case kFrameMulConstR: {
        const Frame& A = f[a[0]];
        const Frame& C = f[in.aux[0]];
        const Vector3 w = mul(A.R, C.p);
        Frame& out = f[in.out];
        out.p = w + A.p;
        out.R.noalias() = A.R.lazyProduct(C.R);
        for (int k = 0; k < nc; ++k) {
          const double* da = d + c[k];
          MMap(o + 6 * k) = CMap(da) + CMap(da + 3).cross(w);
          MMap(o + 6 * k + 3) = CMap(da + 3);
        }
        break;
      }
      case kFrameMulConstL: {
        const Frame& C = f[in.aux[0]];
        const Frame& B = f[a[0]];
        Frame& out = f[in.out];
        out.p = mul(C.R, B.p) + C.p;
        out.R.noalias() = C.R.lazyProduct(B.R);
        for (int k = 0; k < nc; ++k) {
          const double* db = d + c[k];
          MMap(o + 6 * k) = mul(C.R, CMap(db));
          MMap(o + 6 * k + 3) = mul(C.R, CMap(db + 3));
        }
        break;
      }
      case kFrameMulRotJoint:
      case kFrameMulConstRotJoint: {
        const Frame& A = f[a[0]];
        const bool fused = in.op == kFrameMulConstRotJoint;
        const Vector3& axis = v[in.aux[fused ? 1 : 0]];
        Frame& out = f[in.out];
        Vector3 w = Vector3::Zero();
        if (fused) {
          const Frame& C = f[in.aux[0]];
          w = mul(A.R, C.p);
          out.p = w + A.p;
          out.R.noalias() = A.R.lazyProduct(C.R);
        } else {
          out.p = A.p;
          out.R = A.R;
        }
        Vector3 z;  // the joint axis in the reference frame
        if (in.axis >= 0) {
          rotate_columns(out.R, in.axis, s[a[1]]);
          z = out.R.col(in.axis);
        } else {
          const Matrix3 B = out.R;
          out.R.noalias() = B.lazyProduct(detail::axis_angle(axis, s[a[1]]));
          z = mul(out.R, axis);
        }
        for (int k = 0; k < nc; ++k) {
          const double* da = d + c[2 * k];
          const CMap wa(da + 3);
          MMap(o + 6 * k) = CMap(da) + wa.cross(w);
          MMap(o + 6 * k + 3) = wa + d[c[2 * k + 1]] * z;
        }
        break;
      }
      case kFrameMulTransJoint: {
        const Frame& A = f[a[0]];
        const double dq = s[a[1]];
        const Vector3 u = mul(A.R, v[in.aux[0]]);
        const Vector3 w = dq * u;
        Frame& out = f[in.out];
        out.R = A.R;
        out.p = A.p + w;
        for (int k = 0; k < nc; ++k) {
          const double* da = d + c[2 * k];
          const CMap wa(da + 3);
          MMap(o + 6 * k) = CMap(da) + wa.cross(w) + d[c[2 * k + 1]] * u;
          MMap(o + 6 * k + 3) = wa;
        }
        break;
      }
      case kFrameMulInvL: {
        const Frame& A = f[a[0]];
        const Frame& B = f[a[1]];
        const Matrix3 At = A.R.transpose();
        const Vector3 dp = B.p - A.p;
        Frame& out = f[in.out];
        out.R.noalias() = At.lazyProduct(B.R);
        out.p = mul(At, dp);
        for (int k = 0; k < nc; ++k) {
          const double* da = d + c[2 * k];
          const double* db = d + c[2 * k + 1];
          const CMap wa(da + 3);
          MMap(o + 6 * k) = mul(At, Vector3(CMap(db) - CMap(da) - wa.cross(dp)));
          MMap(o + 6 * k + 3) = mul(At, Vector3(CMap(db + 3) - wa));
        }
        break;
      }
      case kRotMulInvL: {
        const Matrix3 At = r[a[0]].transpose();
        r[in.out].noalias() = At.lazyProduct(r[a[1]]);
        for (int k = 0; k < nc; ++k) {
          MMap(o + 3 * k) = mul(At, Vector3(CMap(d + c[2 * k + 1]) - CMap(d + c[2 * k])));
        }
        break;
      }
      case kRotInvMulVec: {
        const Matrix3 At = r[a[0]].transpose();
        const Vector3 x = v[a[1]];
        v[in.out] = mul(At, x);
        for (int k = 0; k < nc; ++k) {
          const CMap wa(d + c[2 * k]);
          MMap(o + 3 * k) = mul(At, Vector3(CMap(d + c[2 * k + 1]) - wa.cross(x)));
        }
        break;
      }
      default:
        break;
    }
  }
}

}  // namespace

void Plan::run(const std::vector<Instruction>& list) noexcept {
  const Pools p{s_.data(), v_.data(), r_.data(), f_.data(), d_.data(), cmap_.data()};
  for (const Instruction& in : list)
    execute<true>(in, p);
}

template <bool kDerivatives>
void Plan::run_selected() noexcept {
  const Pools p{s_.data(), v_.data(), r_.data(), f_.data(), d_.data(), cmap_.data()};
  const Instruction* const list = cycle_.data();
  for (int w = 0; w < words_; ++w) {
    std::uint64_t bits = need_[static_cast<std::size_t>(w)];
    while (bits != 0) {
      const int i = 64 * w + std::countr_zero(bits);
      bits &= bits - 1;
      execute<kDerivatives>(list[i], p);
    }
  }
}

}  // namespace baton::expr
