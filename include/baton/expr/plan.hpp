#pragma once
// Compiled evaluation plans: a set of output expressions lowered once (setup time, allocates,
// throws baton::Error) into a flat, topologically sorted instruction list with preallocated
// storage; per cycle, evaluate() computes all output values and all their partial derivatives
// w.r.t. the plan's variable columns in one forward sweep — noexcept, no allocation, no locks, no
// I/O. evaluate(OutputSet) does the same for a chosen subset of the outputs, running only the
// instructions they depend on; evaluate_values(OutputSet) computes values only (a cheap pre-check,
// e.g. a bounding-sphere distance that lets a caller skip a row).
//
// Jacobian layout (columns in the order of the PlanBuilder's variable list; a column an output does
// not depend on is 0):
//   Output<double>   1 × n     ∂s/∂x
//   Output<Vector3>  3 × n     ∂v/∂x
//   Output<Matrix3>  3 × n     ω per column, ∂R/∂x_j = [ω_j]× R (reference frame)
//   Output<Frame>    6 × n     rows 0–2 ∂p/∂x_j, rows 3–5 ω_j (geometric Jacobian, linear first)

#include <Eigen/Core>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "baton/expr/expression.hpp"
#include "baton/expr/types.hpp"

namespace baton::expr {

/// A typed handle to an output of a Plan (T: double, Vector3, Matrix3 or Frame).
template <class T>
struct Output {
  int slot = -1;  ///< the output's index in its plan (-1: none)
};
/// A typed handle to an input channel of a Plan (T: double, Vector3, Matrix3 or Frame).
template <class T>
struct Input {
  int slot = -1;  ///< the channel's value slot in its plan (-1: none)
};

class Plan;

/// A subset of a plan's outputs (a bit per output). Made by Plan::output_set() at setup (allocates
/// once); the per-cycle calls below are noexcept and allocation-free. Handles must belong to the
/// plan the set was made for (unchecked).
class OutputSet {
 public:
  /// An empty set of no plan's outputs (use Plan::output_set()).
  OutputSet() = default;
  /// Adds output `o`.
  template <class T>
  void insert(Output<T> o) noexcept {
    bits_[word(o.slot)] |= bit(o.slot);
  }
  /// Removes output `o`.
  template <class T>
  void erase(Output<T> o) noexcept {
    bits_[word(o.slot)] &= ~bit(o.slot);
  }
  /// Adds (`on`) or removes output `o`.
  template <class T>
  void set(Output<T> o, bool on) noexcept {
    on ? insert(o) : erase(o);
  }
  /// Whether output `o` is in the set.
  template <class T>
  bool contains(Output<T> o) const noexcept {
    return (bits_[word(o.slot)] & bit(o.slot)) != 0;
  }
  /// Removes every output.
  void clear() noexcept;
  /// Every output of the plan.
  void insert_all() noexcept;
  /// Number of outputs in the set.
  int count() const noexcept;
  /// Number of outputs of the plan the set was made for.
  int capacity() const noexcept { return capacity_; }

 private:
  friend class Plan;
  static std::size_t word(int slot) noexcept { return static_cast<std::size_t>(slot) / 64; }
  static std::uint64_t bit(int slot) noexcept { return std::uint64_t{1} << (slot % 64); }
  std::vector<std::uint64_t> bits_;
  int capacity_ = 0;
};

/// A subset of a plan's per-cycle instructions (a bit per instruction): what Plan::select() found
/// the outputs of an OutputSet to depend on, kept by a caller whose selection did not change so
/// that a cycle does not select anew, and combined (subtract()) so that an instruction a cycle
/// already ran is not run twice. Made by Plan::instruction_set() at setup (allocates once); the
/// per-cycle calls are noexcept and allocation-free.
class InstructionSet {
 public:
  /// An empty set of no plan's instructions (use Plan::instruction_set()).
  InstructionSet() = default;
  /// Removes every instruction.
  void clear() noexcept;
  /// Removes the instructions of `other` (a set of the same plan).
  void subtract(const InstructionSet& other) noexcept;
  /// Number of instructions in the set.
  int count() const noexcept;

 private:
  friend class Plan;
  std::vector<std::uint64_t> bits_;
};

/// Collects the variable columns and the outputs of a plan, then compiles it.
class PlanBuilder {
 public:
  /// The derivative columns, in this order. Each must be a variable leaf (variable()), without
  /// duplicates; throws baton::Error naming the offending entry otherwise.
  explicit PlanBuilder(std::vector<ScalarExpr> variables);

  /// Adds a scalar output (its Jacobian: 1 × n).
  Output<double> add(const ScalarExpr& e);
  /// Adds a vector output (its Jacobian: 3 × n).
  Output<Vector3> add(const VectorExpr& e);
  /// Adds a rotation output (its Jacobian: 3 × n angular velocities, reference frame).
  Output<Matrix3> add(const RotationExpr& e);
  /// Adds a frame output (its Jacobian: 6 × n, linear rows first).
  Output<Frame> add(const FrameExpr& e);

  /// Lowers the outputs into a Plan. Throws baton::Error if an output depends on a variable that
  /// is not a column (naming it) or an input name is used with two types (naming it).
  Plan compile() const;

 private:
  std::vector<ScalarExpr> variables_;
  std::vector<detail::NodePtr> outputs_;
};

namespace detail {
/// One instruction of a plan (an implementation detail; see src/expr/plan.cpp).
struct Instruction {
  std::uint16_t op = 0;
  std::uint16_t nops = 0;    // operands with derivatives (columns of cmap)
  std::int32_t ncols = 0;    // derivative columns of the result
  std::int32_t out = 0;      // result index in its value pool
  std::int32_t arg[4] = {};  // operand indices in their value pools (n-ary ops: arg[0] is the
                             // offset of their indices in the operand pool, arg[1] their count)
  std::int32_t aux[2] = {};  // extra constants (pool indices) or small integers
  std::int32_t axis = -1;    // joint fast paths: 0, 1, 2 for the unit axes x, y, z; -1 other
  std::int32_t dout = 0;     // offset of the result's derivative block in the arena
  std::int32_t cmap = 0;     // offset in the column map: [k * nops + j] = operand j's block
};
struct OutputSlot {
  std::int32_t type = 0;   // 0 scalar, 1 vector, 2 rotation, 3 frame
  std::int32_t value = 0;  // index in its value pool
  std::int32_t rows = 0;   // derivative rows: 1, 3, 3 or 6
  std::int32_t dnode = 0;  // the node's derivative block
  std::int32_t ncols = 0;  // the node's columns
  std::int32_t cols = 0;   // offset of the node's column list in Plan::columns_
  std::int32_t jac = 0;    // offset of the dense rows × n Jacobian
};
struct InputSlot {
  std::string name;
  std::int32_t type = 0;
  std::int32_t value = 0;
};
}  // namespace detail

/// A compiled set of outputs. Copyable and movable (copies are independent).
class Plan {
 public:
  /// A scalar output's Jacobian: 1 × num_variables(), a view into the plan.
  using Jacobian1 = Eigen::Map<const Eigen::Matrix<double, 1, Eigen::Dynamic>>;
  /// A vector's or rotation's Jacobian: 3 × num_variables(), a view into the plan.
  using Jacobian3 = Eigen::Map<const Eigen::Matrix<double, 3, Eigen::Dynamic>>;
  /// A frame's Jacobian: 6 × num_variables() (∂p/∂x over ω), a view into the plan.
  using Jacobian6 = Eigen::Map<const Eigen::Matrix<double, 6, Eigen::Dynamic>>;

  // --- setup-time helpers -------------------------------------------------------------------
  /// The number n of derivative columns.
  int num_variables() const noexcept { return static_cast<int>(variable_names_.size()); }
  /// The columns' variable names, in column order.
  std::span<const std::string> variable_names() const noexcept { return variable_names_; }
  /// The columns' variable kinds, in column order.
  std::span<const VariableKind> variable_kinds() const noexcept { return variable_kinds_; }
  /// The column of a variable, or -1 if it is not one of the plan's columns.
  int column(const ScalarExpr& variable) const noexcept;
  /// Per-cycle instructions (after constant folding, fusion and sharing).
  int num_instructions() const noexcept { return static_cast<int>(cycle_.size()); }
  /// Instructions evaluated once at compile (folded constant sub-trees).
  int num_constant_instructions() const noexcept { return num_constant_instructions_; }
  /// Size of the derivative arena [doubles] (a measure of the sparsity exploited).
  int derivative_arena_size() const noexcept { return static_cast<int>(d_.size()); }
  /// The number of outputs added to the builder.
  int num_outputs() const noexcept { return static_cast<int>(outs_.size()); }
  /// An empty set of this plan's outputs (allocates; setup time).
  OutputSet output_set() const;
  /// Per-cycle instructions that evaluate(set) runs: those the outputs in `set` depend on.
  int num_instructions(const OutputSet& set) const noexcept;
  /// An empty set of this plan's instructions (allocates; setup time).
  InstructionSet instruction_set() const;

  /// The handle of a scalar input channel; throws baton::Error if the plan has no input of that
  /// name or it has another type.
  Input<double> input_scalar(std::string_view name) const;
  /// The handle of a vector input channel (throws as input_scalar()).
  Input<Vector3> input_vector(std::string_view name) const;
  /// The handle of a rotation input channel (throws as input_scalar()).
  Input<Matrix3> input_rotation(std::string_view name) const;
  /// The handle of a frame input channel (throws as input_scalar()).
  Input<Frame> input_frame(std::string_view name) const;
  /// Whether the plan has an input channel of that name (of any type).
  bool has_input(std::string_view name) const noexcept;
  /// The input channels: name, type (0 scalar, 1 vector, 2 rotation, 3 frame) and value slot (the
  /// `slot` of the Input<T> handle of that type).
  std::span<const detail::InputSlot> inputs() const noexcept { return inputs_; }

  // --- per cycle: noexcept, no allocation ---------------------------------------------------
  /// Value of variable column `column` (0 ≤ column < num_variables(); unchecked).
  void set_variable(int column, double value) noexcept { s_[var_slot_[column]] = value; }
  /// All columns at once (values.size() must be num_variables(); unchecked). Pass contiguous
  /// storage (a vector, or a head/segment of one): Eigen::Ref copies other expressions.
  void set_variables(const Eigen::Ref<const Eigen::VectorXd>& values) noexcept;
  /// Writes a scalar input channel (its value until the next write).
  void set_input(Input<double> in, double value) noexcept { s_[in.slot] = value; }
  /// Writes a vector input channel.
  void set_input(Input<Vector3> in, const Vector3& value) noexcept { v_[in.slot] = value; }
  /// R must be orthonormal (not checked).
  void set_input(Input<Matrix3> in, const Matrix3& value) noexcept { r_[in.slot] = value; }
  /// value.R must be orthonormal (not checked).
  void set_input(Input<Frame> in, const Frame& value) noexcept { f_[in.slot] = value; }

  /// Values and all partial derivatives of all outputs, in one sweep.
  void evaluate() noexcept;
  /// Values and all partial derivatives of the outputs in `set` (made by this plan's
  /// output_set()): runs only the instructions they depend on, in the order of evaluate(), so their
  /// values and Jacobians are bitwise those of evaluate(). The other outputs keep what an earlier
  /// evaluation left (stale; a sub-expression shared with an output in `set` is updated).
  void evaluate(const OutputSet& set) noexcept;
  /// Values only (no derivative work, Jacobians untouched) of the outputs in `set`: the pre-check
  /// of a row, e.g. a bounding-sphere distance output, before deciding which rows to evaluate.
  void evaluate_values(const OutputSet& set) noexcept;
  /// `into` ← the per-cycle instructions the outputs in `set` depend on (what evaluate(set) runs),
  /// to keep across cycles while `set` does not change.
  void select(const OutputSet& set, InstructionSet& into) const noexcept;
  /// Runs the instructions of `instructions` (made by select(), possibly less what an earlier call
  /// of this cycle ran with derivatives) with derivatives, in the order of evaluate(), then updates
  /// the Jacobians of the outputs in `outputs`. When `instructions` holds every instruction the
  /// outputs depend on that this cycle has not yet run with derivatives, their values and
  /// Jacobians are bitwise those of evaluate(). A cycle's pre-check and its rows:
  ///   evaluate(base, base_outputs); evaluate_values(guards − base); evaluate(rows − base, rows).
  void evaluate(const InstructionSet& instructions, const OutputSet& outputs) noexcept;
  /// Values only of the instructions of `instructions` (no derivative work).
  void evaluate_values(const InstructionSet& instructions) noexcept;
  /// Instructions executed by this plan's evaluations so far (a counter for tests and
  /// diagnostics; constant folding at compile is not counted).
  std::uint64_t instructions_executed() const noexcept { return executed_; }

  /// A scalar output's value (as of the last evaluation).
  double value(Output<double> o) const noexcept { return s_[outs_[o.slot].value]; }
  /// A vector output's value.
  const Vector3& value(Output<Vector3> o) const noexcept { return v_[outs_[o.slot].value]; }
  /// A rotation output's value.
  const Matrix3& value(Output<Matrix3> o) const noexcept { return r_[outs_[o.slot].value]; }
  /// A frame output's value.
  const Frame& value(Output<Frame> o) const noexcept { return f_[outs_[o.slot].value]; }

  /// A scalar output's Jacobian ∂s/∂x (as of the last evaluation with derivatives).
  Jacobian1 jacobian(Output<double> o) const noexcept {
    return Jacobian1(d_.data() + outs_[o.slot].jac, 1, num_variables());
  }
  /// A vector output's Jacobian ∂v/∂x.
  Jacobian3 jacobian(Output<Vector3> o) const noexcept {
    return Jacobian3(d_.data() + outs_[o.slot].jac, 3, num_variables());
  }
  /// A rotation output's Jacobian: column j is ω_j with ∂R/∂x_j = [ω_j]× R (reference frame).
  Jacobian3 jacobian(Output<Matrix3> o) const noexcept {
    return Jacobian3(d_.data() + outs_[o.slot].jac, 3, num_variables());
  }
  /// A frame output's geometric Jacobian: rows 0–2 ∂p/∂x, rows 3–5 ω (reference frame).
  Jacobian6 jacobian(Output<Frame> o) const noexcept {
    return Jacobian6(d_.data() + outs_[o.slot].jac, 6, num_variables());
  }

 private:
  friend class PlanBuilder;
  friend struct Compiler;
  void fold(const std::vector<detail::Instruction>& list) noexcept;
  void run(const std::uint64_t* mask, bool derivatives) noexcept;
  // Collects the instructions of `set` into need_; returns their number.
  int select(const OutputSet& set) noexcept;
  // Sets in `mask` (words_ words) the instructions the outputs of `set` depend on.
  void collect(const OutputSet& set, std::uint64_t* mask) const noexcept;
  void copy_jacobian(const detail::OutputSlot& o) noexcept;
  void copy_jacobians(const OutputSet& set) noexcept;
  int find_input(std::string_view name, int type, const char* what) const;

  std::vector<std::string> variable_names_;
  std::vector<VariableKind> variable_kinds_;
  std::vector<detail::NodePtr> variable_nodes_;
  std::vector<std::int32_t> var_slot_;
  std::vector<detail::InputSlot> inputs_;
  std::vector<detail::OutputSlot> outs_;
  std::vector<detail::Instruction> cycle_;
  int num_constant_instructions_ = 0;
  std::vector<std::int32_t> cmap_;
  std::vector<std::int32_t> operands_;  // operand value indices of n-ary instructions
  std::vector<std::int32_t> columns_;
  // value pools; the derivative arena (also holds the dense output Jacobians)
  std::vector<double> s_;
  std::vector<Vector3> v_;
  std::vector<Matrix3> r_;
  std::vector<Frame> f_;
  std::vector<double> d_;
  // subset evaluation: per output, a mask over cycle_ (words_ words each); scratch for one call
  int words_ = 0;
  std::vector<std::uint64_t> out_mask_;
  std::vector<std::uint64_t> need_;
  std::vector<std::uint64_t> all_;  // every instruction
  std::uint64_t executed_ = 0;
};

}  // namespace baton::expr
