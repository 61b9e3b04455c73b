// Local linear map (LLM), the function approximator of all five online learners of the reaching
// experiment (docs/design/reaching.md §5; paper Sec. V).
//
//   local model k:   centre c_k (fixed), offset o_k, matrix M_k (output_dim x input_dim)
//   kernel:          b_k(x) = exp(-||x - c_k||^2 / r^2)
//   weights:         phi_k = b_k / sum_j b_j, computed as a softmax of the exponents z_k = -||x-c_k||^2/r^2
//   output:          y(x) = sum_k phi_k (o_k + M_k (x - c_k))
//   Jacobian:        dy/dx = sum_k phi_k [M_k + (y_k - y) g_k^T],  y_k = o_k + M_k (x - c_k),
//                    g_k = d z_k / dx = -2 (x - c_k) / r^2
//   derivatives:     dy/do_k = phi_k I,  dy_i/d(M_k)_ij = phi_k (x - c_k)_j
//   update with an output-space learning signal u (learning rate eta):
//                    o_k += eta phi_k u,   M_k += eta phi_k u (x - c_k)^T
//   insertion:       before an update at x, if min_k ||x - c_k|| > r, add a model at c = x with
//                    o = y(x), M = dy/dx (x): y and its slope at x are unchanged.
//
// Initial state. An empty map is the constant init_value (default 0). The first insertion into an
// empty map creates o = init_value + N(0, init_sd^2), M ~ N(0, init_sd^2) entrywise (init_sd = 0:
// o = init_value, M = 0), drawn from the map's own seeded RandomStream: "small random parameters"
// for symmetry breaking (docs/design/reaching.md §5: h^ and f^ start ~N(0, 0.01^2)); "a single constant model" is
// init_value with init_sd = 0 (goal babbling: g = a_home, M = 0). Later insertions copy y and dy/dx.
//
// Neighbour lookup and truncation. Centres are kept in a uniform grid (hash of integer cell
// coordinates) of cell size R = cutoff * r, so all centres within R of x lie in the 3^d cells around
// x's cell; cells whose box is farther than R from x are skipped. NeighbourSearch::Auto looks up
// those cells once the map has >= 512 models spread over more than 3^d cells (f^: 2,000+ models in
// ~300 cells); otherwise (few models, or data filling only a few cells, as e^_c in 6-D where the
// cutoff ball covers much of the data) a dense vectorised scan of all centres is faster (measured:
// docs/online_lga.md). All modes find the same model set. Only models with ||x - c_k|| <= R contribute. When the
// nearest centre is within r of x (always so at training inputs, by insertion), every dropped model has a kernel below
// exp(-(cutoff^2 - 1)) times the largest one (3.4e-4 for the default cutoff 3); when it is not, the map scans all
// models and keeps those with ||x-c_k||^2 <= d_min^2 + R^2 - r^2, the same relative bound. The tests check the
// truncation error against the exact sum.
//
// The hot path (predict_into, jacobian_into, update) reuses member scratch buffers: after warm-up
// it does not allocate. Consequently one LocalLinearMap must not be used from two threads at once.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <unordered_map>
#include <vector>

#include "lga/random_stream.hpp"
#include "lga/types.hpp"

namespace lga {

class ByteReader;
class ByteWriter;

class LocalLinearMap {
 public:
  class NeighbourMemo;

  static constexpr int kMaxGridDim = 8;          // above this the grid is not used (all models scanned)
  static constexpr Index kAutoBruteBelow = 512;  // Auto scans all models below this count

  // How contributing models are found. All modes give the same set (tests check it).
  enum class NeighbourSearch : int {
    Auto = 0,            // dense scan below kAutoBruteBelow models or while #cells <= 3^d,
                         // else the 3^d neighbour-cell lookups (the faster choice, measured)
    Brute = 1,           // scan all models (the reference)
    OccupiedCells = 2,   // scan the list of occupied cells, test adjacency
    NeighbourCells = 3,  // hash lookups of the 3^d cells around x's cell
  };

  // input_dim, output_dim >= 1; radius r > 0 (kernel width and insertion distance); cutoff > 1
  // (neighbour cutoff in units of r).
  LocalLinearMap(Index input_dim, Index output_dim, double radius, double cutoff = 3.0);

  Index input_dim() const noexcept { return din_; }
  Index output_dim() const noexcept { return dout_; }
  double radius() const noexcept { return r_; }
  double cutoff() const noexcept { return cutoff_; }
  Index size() const noexcept { return n_; }  // number of local models
  Index n_parameters() const noexcept { return n_ * dout_ * (1 + din_); }

  // Initial state (see the class comment). init_value has length output_dim; init_sd >= 0.
  void set_init(const Eigen::Ref<const Vector>& init_value, double init_sd, std::uint64_t seed);
  const Vector& init_value() const noexcept { return init_value_; }
  double init_sd() const noexcept { return init_sd_; }
  void set_neighbour_search(NeighbourSearch mode) noexcept {
    search_ = mode;
    cache_valid_ = false;
  }
  NeighbourSearch neighbour_search() const noexcept { return search_; }
  Index n_cells() const noexcept { return static_cast<Index>(cells_.size()); }

  // Model access (k in [0, size())).
  Vector centre(Index k) const;
  Vector offset(Index k) const;
  RowMatrix matrix(Index k) const;
  RowMatrix centres() const;  // size() x input_dim

  // Add a model at centre c with offset o (output_dim) and matrix M (output_dim x input_dim).
  void add_model(const Eigen::Ref<const Vector>& c, const Eigen::Ref<const Vector>& o,
                 const Eigen::Ref<const RowMatrix>& M);
  void set_model(Index k, const Eigen::Ref<const Vector>& o, const Eigen::Ref<const RowMatrix>& M);

  // y(x); an empty map is the constant init_value.
  Vector predict(const Eigen::Ref<const Vector>& x) const;
  void predict_into(const Eigen::Ref<const Vector>& x, Eigen::Ref<Vector> y) const;
  // Rows of X (N x input_dim) -> rows of y (N x output_dim).
  RowMatrix predict_many(const Eigen::Ref<const RowMatrix>& X) const;
  // dy/dx (output_dim x input_dim).
  RowMatrix jacobian(const Eigen::Ref<const Vector>& x) const;
  void jacobian_into(const Eigen::Ref<const Vector>& x, Eigen::Ref<RowMatrix> J) const;
  // Normalised weights phi (size()), zero for models beyond the cutoff.
  Vector weights(const Eigen::Ref<const Vector>& x) const;
  // The exact output summing all models (no cutoff); for tests and diagnostics.
  Vector predict_exact(const Eigen::Ref<const Vector>& x) const;
  // Indices of the models that contribute at x (sorted).
  std::vector<Index> neighbours(const Eigen::Ref<const Vector>& x) const;
  // Distance from x to the nearest centre (infinity if empty); brute force.
  double nearest_distance(const Eigen::Ref<const Vector>& x) const;

  // Insertion rule: if the map is empty or min_k ||x - c_k|| > r, add a model at x with o = y(x),
  // M = dy/dx(x). Returns true if a model was added.
  bool ensure_model(const Eigen::Ref<const Vector>& x);
  // Insertion rule, then o_k += eta phi_k u, M_k += eta phi_k u (x - c_k)^T.
  void update(const Eigen::Ref<const Vector>& x, const Eigen::Ref<const Vector>& u, double eta);
  // Supervised step towards target: update(x, target - y(x), eta).
  void train(const Eigen::Ref<const Vector>& x, const Eigen::Ref<const Vector>& target, double eta);

  // Flat parameter vector theta: for each model k, o_k then M_k row-major.
  Vector parameters() const;
  void set_parameters(const Eigen::Ref<const Vector>& theta);
  // (dy/dtheta)^T u at x (same layout as parameters()): update(x, u, eta) adds eta times this
  // (when no model is inserted).
  Vector parameter_gradient(const Eigen::Ref<const Vector>& x, const Eigen::Ref<const Vector>& u) const;

  // Make the next evaluation or update at x reuse slot `slot` of memo (see NeighbourMemo): when the
  // slot holds x's neighbour set for this map with its current models, that set is loaded (no
  // distances, no kernels computed); otherwise x is gathered as usual and the slot filled. Either
  // way the following predict/update at x gives bit for bit what it gives without priming.
  void prime(const Eigen::Ref<const Vector>& x, NeighbourMemo& memo, Index slot) const;

  // Checkpointing: save appends the full state (models, init, RNG); load replaces *this with it.
  void save(ByteWriter& w) const;
  void load(ByteReader& r);
  std::string to_bytes() const;
  static LocalLinearMap from_bytes(const std::string& data);

  bool operator==(const LocalLinearMap& o) const;

 private:
  struct Cell {
    std::array<std::int32_t, kMaxGridDim> coord;
    std::vector<std::int32_t> members;
    std::vector<double> centres;  // the members' centres, contiguous (members.size() x input_dim)
  };

  void check_x(const Eigen::Ref<const Vector>& x, const char* name) const;
  // The bodies of ensure_model, predict_into and update without their input checks. OnlineLGA
  // checks (c, a, r) once per sample and then calls these on its own, already checked vectors
  // (a replay step makes 12 such calls; the checks were ~4% of a consolidation).
  friend class OnlineLGA;
  bool ensure_model_unchecked(const Eigen::Ref<const Vector>& x);
  // prime() without its checks. borrow: on a memo hit the gathered set is read in place from the
  // memo (no copy) until release_borrowed(); OnlineLGA's replay step borrows and releases around
  // one step, so a borrowed set never outlives the memo contents it points to.
  void prime_unchecked(const double* x, NeighbourMemo& memo, Index slot, bool borrow) const;
  void release_borrowed() const noexcept {
    if (!borrowed_) return;
    borrowed_ = false;
    cache_valid_ = false;
  }
  void predict_unchecked(const Eigen::Ref<const Vector>& x, Eigen::Ref<Vector> y) const;
  void update_unchecked(const Eigen::Ref<const Vector>& x, const Eigen::Ref<const Vector>& u, double eta);
  // Fill cand_/phi_ with the contributing models at x and their normalised weights.
  void gather(const double* x) const;
  void gather_all(const double* x, bool exact) const;
  template <int D>
  void gather_all_impl(const double* x, bool exact) const;
  template <int D>
  void gather_grid_impl(const double* x, const std::array<std::int32_t, kMaxGridDim>& q) const;
  template <int D, int O, bool kLocal>
  void local_outputs_impl(const double* x) const;
  template <int D, int O>
  void step_impl(const double* x, const double* u, double eta);
  void finish_weights() const;
  // y_ = y(x) at the gathered models; with local = true also yk_ (ncand x dout), the local models'
  // outputs y_k (only the Jacobian needs them).
  void local_outputs(const double* x, bool local = false) const;
  // The gathered set every consumer reads: cand_/phi_, or the borrowed memo entry.
  const std::int32_t* g_cand() const noexcept { return borrowed_ ? vcand_ : cand_.data(); }
  const double* g_phi() const noexcept { return borrowed_ ? vphi_ : phi_.data(); }
  std::size_t g_size() const noexcept { return borrowed_ ? vm_ : cand_.size(); }
  bool cell_of(const double* x, std::array<std::int32_t, kMaxGridDim>& cell) const;
  std::uint64_t pack(const std::array<std::int32_t, kMaxGridDim>& cell) const;
  void grid_insert(std::int32_t k);
  void rebuild_grid();
  void transpose_append(Index k);
  void step(const double* x, const double* u, double eta);  // the update on the gathered models

  // Model k is one record [c_k | o_k | pad | M_k row-major | pad] of record_stride doubles, a whole
  // number of cache lines (64-byte aligned), M_k starting at a multiple of 4 doubles: an evaluation
  // or update touches the few lines of each contributing model only, with whole-vector loads.
  static constexpr Index matrix_offset(Index din, Index dout) { return (din + dout + 3) / 4 * 4; }
  static constexpr Index record_stride(Index din, Index dout) {
    return (matrix_offset(din, dout) + dout * din + 7) / 8 * 8;
  }
  const double* rec(Index k) const { return reinterpret_cast<const double*>(models_.data()) + k * stride_; }
  double* rec(Index k) { return reinterpret_cast<double*>(models_.data()) + k * stride_; }
  const double* c_ptr(Index k) const { return rec(k); }
  const double* o_ptr(Index k) const { return rec(k) + din_; }
  const double* m_ptr(Index k) const { return rec(k) + moff_; }
  double* o_ptr(Index k) { return rec(k) + din_; }
  double* m_ptr(Index k) { return rec(k) + moff_; }
  void append_record(const double* c, const double* o, const double* M);  // M row-major

  Index din_, dout_;
  double r_, cutoff_, inv_r2_, R2_;
  Index n_ = 0;
  struct alignas(64) Line {
    double v[8];
  };
  Index stride_ = 0, moff_ = 0;  // doubles per model record (a multiple of 8), offset of M_k in it
  std::vector<Line> models_;     // n_ records; padding zero
  // Fingerprint of everything the neighbour sets and weights depend on (input_dim, r, cutoff, the
  // centres in order), kept up to date by add_model/load; NeighbourMemo entries carry it.
  std::uint64_t centres_hash_ = 0;
  void hash_reset();
  void hash_centre(Index k);
  std::vector<double> centres_t_;  // dimension-major copy of the centres (capacity cap_t_ per dim)
  Index cap_t_ = 0;

  // Spatial grid of cell size R = cutoff * r.
  bool use_grid_;
  int bits_ = 0;
  std::int32_t coord_lo_ = 0, coord_hi_ = 0;
  std::vector<Cell> cells_;
  std::unordered_map<std::uint64_t, std::int32_t> cell_index_;
  std::vector<std::int32_t> outside_;                            // models whose cell is outside the packable range
  std::vector<std::array<std::int32_t, kMaxGridDim>> offsets3_;  // the 3^d neighbour offsets
  NeighbourSearch search_ = NeighbourSearch::Auto;

  Vector init_value_;
  double init_sd_ = 0.0;
  RandomStream rng_;

  // Scratch of the hot path (mutable: evaluation reuses buffers, see the class comment).
  mutable std::vector<std::int32_t> cand_;
  mutable std::vector<double> z_, phi_, yk_, y_, dx_;
  mutable double cand_d2min_ = 0.0;
  // A memo entry read in place (prime_unchecked with borrow), valid while borrowed_.
  mutable const std::int32_t* vcand_ = nullptr;
  mutable const double* vphi_ = nullptr;
  mutable std::size_t vm_ = 0;
  mutable bool borrowed_ = false;
  mutable std::vector<double> d2buf_;  // smallest squared distance among the candidates
  // gather() result cache: the candidates and weights depend only on x and the centres, so a
  // predict followed by an update at the same x (the LGA step) gathers once.
  mutable std::vector<double> cache_x_;
  mutable bool cache_valid_ = false;
  Vector u_;
};

// Memo of neighbour sets for inputs that recur while the centres stay fixed: the replay of
// consolidation visits the same 10,000 samples 10 times, and at a training input no model is ever
// inserted again (a centre within r exists), so the contributing models and their weights phi_k,
// which depend only on x and the centres, are the same on every pass. A slot stores exactly what
// the map's gather computed (candidate indices, phi, nearest squared distance) and its input x.
// The memo empties itself when it is used with a map of other centres (a fingerprint of radius,
// cutoff and all centres in order, so also after an insertion or a load: a new centre can change
// every weight) or another search mode, and a slot is refilled when primed with a different x, so
// a stale entry is never used. Scratch only: not part of any saved state. Memory: slots x (24 bytes + mean
// neighbour count x 12 bytes + (1 + input_dim) x 8 bytes).
class LocalLinearMap::NeighbourMemo {
 public:
  // A memo stores at most max_entries neighbours over all slots (12 bytes each; the default, 2^25,
  // is ~400 MB); inputs primed beyond that are gathered as usual and not stored (still exact).
  static constexpr std::size_t kDefaultMaxEntries = std::size_t(1) << 25;
  explicit NeighbourMemo(Index slots = 0, std::size_t max_entries = kDefaultMaxEntries) : max_entries_(max_entries) {
    reset(slots);
  }
  void set_max_entries(std::size_t n) noexcept { max_entries_ = n; }
  std::size_t max_entries() const noexcept { return max_entries_; }
  // slots >= 0; all slots empty (capacity kept, so a reused memo does not reallocate).
  void reset(Index slots);
  // For the next replay of a buffer of `slots` rows: reset(slots) unless the memo has that many
  // slots already; then its entries stay (each is used only while its input and the map's centres
  // are unchanged, so the rows the buffer kept, in an epoch that inserted no model, skip their
  // first gather too). Entries of refilled slots are dead space; once it outgrows the live entries
  // all entries are dropped.
  void prepare(Index slots);
  Index slots() const noexcept { return static_cast<Index>(slot_.size()); }
  Index filled() const noexcept { return filled_; }              // slots holding an entry
  std::size_t entries() const noexcept { return cand_.size(); }  // stored neighbours, all slots
  // Hint the CPU to fetch slot's entry into cache (the replay knows its next sample; an entry is a
  // few KB somewhere in a memo of tens of MB, so without this every visit waits for memory).
  void prefetch(Index slot) const noexcept;
  // Hint the CPU to fetch slot's bookkeeping (where its entry lies), which prefetch(slot) reads:
  // the replay asks for this two samples ahead, so that prefetch does not wait for it.
  void prefetch_index(Index slot) const noexcept {
    if (slot < 0 || slot >= slots()) return;
    __builtin_prefetch(slot_.data() + slot);
  }

 private:
  friend class LocalLinearMap;
  void clear_entries(const LocalLinearMap& map);
  bool belongs_to(const LocalLinearMap& map) const noexcept;

  // The map state the entries belong to: the centres' fingerprint, count, dimension and search mode.
  std::uint64_t hash_ = 0;
  Index n_models_ = -1, din_ = 0, filled_ = 0;
  int mode_ = -1;
  std::size_t max_entries_ = kDefaultMaxEntries;
  // A slot's entry: its m candidate indices at cand_[cand_at..], and [d2min, x (din_), phi (m)] at
  // num_[num_at..], so that a visit reads one slot record and two contiguous ranges.
  struct Slot {
    std::int64_t num_at = -1;  // -1: empty
    std::int64_t cand_at = 0;
    std::int64_t count = 0;
  };
  std::vector<Slot> slot_;
  std::size_t live_words_ = 0;  // cand_ + num_ elements of the entries slots point to
  std::vector<std::int32_t> cand_;
  std::vector<double> num_;
};

}  // namespace lga
