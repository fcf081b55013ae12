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
#include "expr/kernels.hpp"
#include "expr/node.hpp"

namespace baton::expr {

using detail::Code;
using detail::code;
using detail::execute;
using detail::Instruction;
using detail::Node;
using detail::NodePtr;
using detail::Op;
using detail::Pools;
using detail::Type;

namespace {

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

// 0, 1, 2 if a is exactly the unit x, y, z axis; −1 otherwise.
int unit_axis_index(const Vector3& a) {
  for (int i = 0; i < 3; ++i) {
    if (a == Vector3::Unit(i)) return i;
  }
  return -1;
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
    if (detail::is_leaf(n->op)) {
      lower_leaf(n, i);
      i.lowered = true;
      return i;
    }

    Instruction in;
    // The operands: their values are read (arg[] or the operand pool), their derivative blocks go
    // to the column map.
    std::vector<const Node*> ops;

    auto generic = [&] {
      in.op = code(n->op);
      for (const auto& arg : n->args)
        ops.push_back(arg.get());
    };

    if (n->op == Op::frame_mul && !i.constant) {
      const Node* a = n->args[0].get();
      const Node* b = n->args[1].get();
      if (at(b).constant) {
        // (F · C₁ · … · C_k) · C with constant leaves (a chain's fixed joints): F times their
        // product, taken here, one instruction instead of k + 1.
        const Node* base = a;
        Frame product;
        bool folded = false;
        if (b->op == Op::constant) {
          product = Frame{b->m, b->v};
          while (base->op == Op::frame_mul && at(base).uses == 1 && !at(base).constant &&
                 base->args[1]->op == Op::constant) {
            const Node* c = base->args[1].get();
            product = Frame{c->m * product.R, c->m * product.p + c->v};
            base = base->args[0].get();
            folded = true;
          }
        }
        in.op = code(Code::frame_mul_const_r);
        if (folded) {
          plan.f_.push_back(product);
          in.aux[0] = static_cast<int>(plan.f_.size()) - 1;
        } else {
          in.aux[0] = lower(b).value;
        }
        ops = {base};
      } else if (is_joint_rot(b, *this)) {
        const Node* rot = b->args[0].get();
        const Node* q = rot->args[0].get();
        const bool fuse =
            a->op == Op::frame_mul && at(a).uses == 1 && !at(a).constant && at(a->args[1]).constant;
        if (fuse) {
          in.op = code(Code::frame_mul_const_rot_joint);
          in.aux[0] = lower(a->args[1].get()).value;
          ops = {a->args[0].get()};
        } else {
          in.op = code(Code::frame_mul_rot_joint);
          ops = {a};
        }
        in.aux[fuse ? 1 : 0] = new_vector_constant(rot->v);
        in.axis = unit_axis_index(rot->v);
        ops.push_back(q);
      } else if (is_joint_trans(b, *this)) {
        const Node* m = b->args[0].get();
        in.op = code(Code::frame_mul_trans_joint);
        in.aux[0] = lower(m->args[1].get()).value;
        ops = {a, m->args[0].get()};
      } else if (a->op == Op::frame_inv && at(a).uses == 1) {
        in.op = code(Code::frame_mul_inv_l);
        ops = {a->args[0].get(), b};
      } else if (at(a).constant) {
        in.op = code(Code::frame_mul_const_l);
        in.aux[0] = lower(a).value;
        ops = {b};
      } else {
        generic();
      }
    } else if ((n->op == Op::rot_mul || n->op == Op::rot_mul_vec) && !i.constant &&
               n->args[0]->op == Op::rot_inv && at(n->args[0]).uses == 1) {
      in.op = n->op == Op::rot_mul ? code(Code::rot_mul_inv_l) : code(Code::rot_inv_mul_vec);
      ops = {n->args[0]->args[0].get(), n->args[1].get()};
    } else {
      generic();
    }

    if (in.op == code(n->op)) {  // a generic node: the op's payload (op table)
      switch (detail::op_info(n->op).payload) {
        case detail::Payload::none:
          break;
        case detail::Payload::index:
          in.aux[0] = n->index;
          break;
        case detail::Payload::vector:
          in.aux[0] = new_vector_constant(n->v);
          break;
        case detail::Payload::scalar:
          plan.s_.push_back(n->s);
          in.aux[0] = static_cast<int>(plan.s_.size()) - 1;
          break;
      }
    }

    const int nd = static_cast<int>(ops.size());
    std::vector<const Info*> dinfo;
    std::vector<int> values;
    for (const Node* op : ops)
      values.push_back(lower(op).value);
    if (in.op == code(n->op) && detail::op_info(n->op).arity == detail::kAnyArity) {
      in.arg[0] = static_cast<int>(plan.operands_.size());
      in.arg[1] = nd;
      plan.operands_.insert(plan.operands_.end(), values.begin(), values.end());
    } else {
      std::copy(values.begin(), values.end(), std::begin(in.arg));
    }
    std::vector<int> cols;
    for (const Node* op : ops) {
      dinfo.push_back(&at(op));
      std::vector<int> merged;
      const auto& c = dinfo.back()->cols;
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
        const int arows = detail::rows_of(ops[static_cast<std::size_t>(k)]->type);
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
      for (const Node* op : ops) {
        const int j = at(op).instr;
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
  plan.all_.assign(words, ~std::uint64_t{0});
  if (ni % 64 != 0) plan.all_.back() = (std::uint64_t{1} << (ni % 64)) - 1;
  plan.out_mask_.assign(outputs_.size() * words, 0);
  for (std::size_t o = 0; o < outputs_.size(); ++o) {
    const int i = c.at(outputs_[o]).instr;
    if (i < 0) continue;  // a leaf or a folded constant: nothing to run
    std::copy_n(mask.data() + static_cast<std::size_t>(i) * words, words,
                plan.out_mask_.data() + o * words);
  }
  plan.num_constant_instructions_ = static_cast<int>(c.setup.size());
  plan.fold(c.setup);  // constant folding: evaluated once, here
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

// (Callers skip an output whose Jacobian is the node's own block: o.ncols == num_variables().)
void Plan::copy_jacobian(const detail::OutputSlot& o) noexcept {
  double* d = d_.data();
  const int* cols = columns_.data() + o.cols;
  // The block's rows as a compile-time constant (1, 3 or 6), so that a column is one move.
  const auto copy = [&]<int R>() {
    const double* src = d + o.dnode;
    double* dst = d + o.jac;
    for (int k = 0; k < o.ncols; ++k) {
      for (int r = 0; r < R; ++r)
        dst[cols[k] * R + r] = src[k * R + r];
    }
  };
  switch (o.rows) {
    case 1:
      copy.template operator()<1>();
      return;
    case 3:
      copy.template operator()<3>();
      return;
    default:
      copy.template operator()<6>();
      return;
  }
}

void Plan::evaluate() noexcept {
  run(all_.data(), true);
  executed_ += cycle_.size();
  const int n = num_variables();
  for (const auto& o : outs_) {
    if (o.ncols != n) copy_jacobian(o);
  }
}

void Plan::collect(const OutputSet& set, std::uint64_t* mask) const noexcept {
  const std::size_t words = static_cast<std::size_t>(words_);
  std::fill(mask, mask + words, std::uint64_t{0});
  for (std::size_t w = 0; w < set.bits_.size(); ++w) {
    std::uint64_t bits = set.bits_[w];
    while (bits != 0) {
      const std::size_t o = 64 * w + static_cast<std::size_t>(std::countr_zero(bits));
      bits &= bits - 1;
      const std::uint64_t* m = out_mask_.data() + o * words;
      for (std::size_t k = 0; k < words; ++k)
        mask[k] |= m[k];
    }
  }
}

int Plan::select(const OutputSet& set) noexcept {
  collect(set, need_.data());
  int count = 0;
  for (const std::uint64_t word : need_)
    count += std::popcount(word);
  return count;
}

void Plan::copy_jacobians(const OutputSet& set) noexcept {
  const int n = num_variables();
  for (std::size_t w = 0; w < set.bits_.size(); ++w) {
    std::uint64_t bits = set.bits_[w];
    while (bits != 0) {
      const std::size_t o = 64 * w + static_cast<std::size_t>(std::countr_zero(bits));
      bits &= bits - 1;
      if (outs_[o].ncols != n) copy_jacobian(outs_[o]);
    }
  }
}

void Plan::evaluate(const OutputSet& set) noexcept {
  executed_ += static_cast<std::uint64_t>(select(set));
  run(need_.data(), true);
  copy_jacobians(set);
}

void Plan::evaluate_values(const OutputSet& set) noexcept {
  executed_ += static_cast<std::uint64_t>(select(set));
  run(need_.data(), false);
}

InstructionSet Plan::instruction_set() const {
  InstructionSet set;
  set.bits_.assign(static_cast<std::size_t>(words_), 0);
  return set;
}

void Plan::select(const OutputSet& set, InstructionSet& into) const noexcept {
  collect(set, into.bits_.data());
}

void Plan::evaluate(const InstructionSet& instructions, const OutputSet& outputs) noexcept {
  executed_ += static_cast<std::uint64_t>(instructions.count());
  run(instructions.bits_.data(), true);
  copy_jacobians(outputs);
}

void Plan::evaluate_values(const InstructionSet& instructions) noexcept {
  executed_ += static_cast<std::uint64_t>(instructions.count());
  run(instructions.bits_.data(), false);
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

// --- InstructionSet -----------------------------------------------------------------------------

void InstructionSet::clear() noexcept {
  std::fill(bits_.begin(), bits_.end(), std::uint64_t{0});
}

void InstructionSet::subtract(const InstructionSet& other) noexcept {
  for (std::size_t k = 0; k < bits_.size(); ++k)
    bits_[k] &= ~other.bits_[k];
}

int InstructionSet::count() const noexcept {
  int n = 0;
  for (const std::uint64_t word : bits_)
    n += std::popcount(word);
  return n;
}

void Plan::fold(const std::vector<Instruction>& list) noexcept {
  const Pools p{s_.data(), v_.data(),    r_.data(),       f_.data(),
                d_.data(), cmap_.data(), operands_.data()};
  for (const Instruction& in : list)
    execute(in, p, in.ncols);
}

// The one per-cycle loop (all evaluations run this same code, so a subset's results are bitwise
// those of the full evaluation): the instructions of `mask`, in order.
void Plan::run(const std::uint64_t* mask, bool derivatives) noexcept {
  const Pools p{s_.data(), v_.data(),    r_.data(),       f_.data(),
                d_.data(), cmap_.data(), operands_.data()};
  const Instruction* const list = cycle_.data();
  for (int w = 0; w < words_; ++w) {
    std::uint64_t bits = mask[w];
    while (bits != 0) {
      const Instruction& in = list[64 * w + std::countr_zero(bits)];
      bits &= bits - 1;
      execute(in, p, derivatives ? in.ncols : 0);
    }
  }
}

}  // namespace baton::expr
