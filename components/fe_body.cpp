#include "flexframe/components/fe_body.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <Eigen/Eigenvalues>
#include <Eigen/SparseCholesky>
#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <iomanip>
#include <limits>
#include <set>
#include <sstream>
#include <tuple>

#include "flexframe/core/errors.hpp"
#include "flexframe/core/output_file.hpp"
#include "flexframe/core/text.hpp"

namespace flexframe {

namespace {

// What the files of an FE folder may hold (docs/fe-import.md, "What the files may hold").

/// The longest line [bytes]: a node set of 100,000 ids fits on one line (CalculiX writes at most
/// 132 characters); a longer one is a file of another kind, and reading it whole would be
/// unbounded.
constexpr std::size_t kMaxLine = std::size_t{1} << 20;
/// Node ids are positive, as CalculiX, Abaqus and Nastran number them, and fit an int.
constexpr long long kMaxId = std::numeric_limits<int>::max();
/// |coordinate| [m]: 1000 km, beyond any part meshed in metres; a larger value is a unit or
/// format mistake.
constexpr double kMaxCoordinate = 1e6;
/// Each matrix's largest |entry|, its scale. SI values of real parts lie far inside (a micro-
/// machined beam's rotary inertia is about 1e-25 kg·m², stiff steel parts about 1e15 N/m). The
/// frequencies are formed from products and quotients of up to five entries (subspace iteration:
/// y = K⁻¹·M·x, then yᵀ·M·y ~ s_M³/s_K²): 1e±250 for scales in this range, about 1e±280 with the
/// conditioning the clamped-stiffness check allows, inside a double's 1e±308 — no overflow (inf,
/// "nan Hz") and no underflow (zero).
constexpr double kMinScale = 1e-50, kMaxScale = 1e50;
const char* const kScaleRule =
    "the largest |entry| of each matrix must lie between 1e-50 and 1e50 (give SI units: kg, N/m, "
    "m): the eigen-analysis multiplies up to five entries, which must not overflow or underflow";
/// Entries of one file: both triangles of a symmetric file (up to twice its entries) must fit
/// Eigen's 32-bit sparse index.
constexpr long long kMaxEntries = std::numeric_limits<int>::max() / 2;
/// The shortest entry line, "1 1 0" and its line end [bytes]: room is made for at most the
/// entries that the rest of a file can hold, whatever its size line announces.
constexpr long long kMinEntryBytes = 6;

std::string trim(const std::string& s) {
  const auto a = s.find_first_not_of(" \t\r");
  if (a == std::string::npos) return "";
  const auto b = s.find_last_not_of(" \t\r");
  return s.substr(a, b - a + 1);
}

/// `text` (a leading '+' allowed) as a whole number >= 0; false if it is none or beyond long long.
bool parse_whole(const std::string& text, long long& v) {
  const char* first = text.data();
  const char* last = text.data() + text.size();
  if (first != last && *first == '+') ++first;
  if (first == last || *first == '-') return false;
  const auto [end, ec] = std::from_chars(first, last, v);
  return ec == std::errc() && end == last;
}

/// A node id from `text` (1 .. kMaxId), else an error stating that rule.
int node_id(const std::string& text, const std::string& at) {
  long long v = 0;
  if (!parse_whole(text, v) || v < 1 || v > kMaxId)
    throw ParameterError(at + ": a node id must be a whole number from 1 to " +
                         std::to_string(kMaxId) + ", got '" + printable(text) + "'");
  return static_cast<int>(v);
}

/// A text file of an FE folder, read line by line. Only a regular file is read (a symlink is
/// followed to it): a directory would read as empty, a FIFO or a device could block or never end.
/// It is opened without blocking, so a FIFO is refused at once, not waited on.
class TextFile {
 public:
  TextFile(const std::string& path, const std::string& owner)
      : where_(owner + ": " + printable(path)), buffer_(std::size_t{1} << 16) {
    fd_ = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC | O_NOCTTY);
    if (fd_ < 0)
      throw ParameterError(where_ + ": cannot read the file (" + std::strerror(errno) + ")");
    struct stat s {};
    std::string wrong;
    if (::fstat(fd_, &s) != 0)
      wrong = std::string(": cannot read the file (") + std::strerror(errno) + ")";
    else if (S_ISDIR(s.st_mode))
      wrong = ": is a directory; expected a file";
    else if (!S_ISREG(s.st_mode))
      wrong = ": is not a regular file (a FIFO, a device or a socket); expected a file";
    if (!wrong.empty()) {
      ::close(fd_);
      throw ParameterError(where_ + wrong);
    }
    size_ = static_cast<long long>(s.st_size);
  }
  ~TextFile() { ::close(fd_); }
  TextFile(const TextFile&) = delete;
  TextFile& operator=(const TextFile&) = delete;

  /// The next line, without its line end ("\n" or "\r\n"); false at the end of the file.
  /// @throws ParameterError for a line longer than kMaxLine or a failed read.
  bool next(std::string& line) {
    line.clear();
    bool any = false;
    for (;;) {
      if (begin_ == end_) {
        const ssize_t got = ::read(fd_, buffer_.data(), buffer_.size());
        if (got < 0 && errno == EINTR) continue;
        if (got < 0) throw ParameterError(where_ + ": cannot read (" + std::strerror(errno) + ")");
        if (got == 0) {
          if (!any) return false;
          break;  // the last line has no line end
        }
        begin_ = 0;
        end_ = static_cast<std::size_t>(got);
      }
      any = true;
      const char* start = buffer_.data() + begin_;
      const auto* nl = static_cast<const char*>(std::memchr(start, '\n', end_ - begin_));
      const std::size_t take = nl ? static_cast<std::size_t>(nl - start) : end_ - begin_;
      if (line.size() + take > kMaxLine)
        throw ParameterError(where_ + " line " + std::to_string(number_ + 1) + ": longer than " +
                             std::to_string(kMaxLine) +
                             " bytes, the longest line a file of an FE folder may hold");
      line.append(start, take);
      begin_ += take;
      consumed_ += static_cast<long long>(take);
      if (nl) {
        ++begin_;
        ++consumed_;
        break;
      }
    }
    ++number_;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    return true;
  }
  /// "owner: path", for messages.
  const std::string& where() const { return where_; }
  /// "owner: path line N" of the line last read.
  std::string at() const { return where_ + " line " + std::to_string(number_); }
  long long number() const { return number_; }
  /// The bytes not read yet, by the size the file had when it was opened.
  long long bytes_left() const { return std::max(0LL, size_ - consumed_); }

 private:
  int fd_ = -1;
  std::string where_;
  std::vector<char> buffer_;
  std::size_t begin_ = 0, end_ = 0;
  long long number_ = 0, consumed_ = 0, size_ = 0;
};

struct DataLine {
  long long number;
  std::string text;  ///< trimmed
};

/// The lines of a text file with their numbers, without blank and comment (`*`, `#`) lines.
std::vector<DataLine> data_lines(TextFile& file) {
  std::vector<DataLine> out;
  for (std::string line; file.next(line);) {
    std::string t = trim(line);
    if (t.empty() || t[0] == '#' || t[0] == '*') continue;
    out.push_back({file.number(), std::move(t)});
  }
  return out;
}

/// The fields of a line separated by commas and blanks.
std::vector<std::string> fields(const std::string& line) {
  std::string s = line;
  std::replace(s.begin(), s.end(), ',', ' ');
  std::istringstream in(s);
  std::vector<std::string> out;
  for (std::string f; in >> f;) out.push_back(f);
  return out;
}

/// Each matrix's scale (kMinScale .. kMaxScale; all zero passes, the mass or the clamped
/// stiffness is refused later).
bool scale_ok(double largest) {
  return largest == 0.0 || (largest >= kMinScale && largest <= kMaxScale);
}

/// One entry of a Matrix Market file and the line it came from.
struct MarketEntry {
  int row, col;  ///< from 0
  double value;
  long long line;
};

/// The n × n symmetric matrix of a Matrix Market file, n the dof map's count. Parsed here line by
/// line, each line checked; the size line is compared with n and with what the rest of the file
/// can hold before anything of its size is allocated.
SparseMatrixd read_matrix(const std::string& path, int n, const std::string& owner) {
  TextFile file(path, owner);
  const std::string& where = file.where();
  std::string banner;
  if (!file.next(banner))
    throw ParameterError(where + ": is empty; expected a Matrix Market file (docs/fe-import.md)");
  std::istringstream words(banner);
  std::string w[5];
  words >> w[0] >> w[1] >> w[2] >> w[3] >> w[4];
  if (w[0] != "%%MatrixMarket" || w[1] != "matrix" || w[2] != "coordinate" ||
      (w[3] != "real" && w[3] != "integer") || (w[4] != "symmetric" && w[4] != "general"))
    throw ParameterError(where + ": line 1 must be '%%MatrixMarket matrix coordinate real " +
                         "symmetric' (or general), got '" + printable(banner) + "'");
  const bool symmetric = w[4] == "symmetric";
  long long announced = -1;
  std::vector<MarketEntry> entries;
  double scale = 0.0;
  long long scale_line = 0;
  for (std::string line; file.next(line);) {
    const std::string t = trim(line);
    const std::string at = file.at();
    if (announced < 0 && (t.empty() || t[0] == '%')) continue;
    const long long count = static_cast<long long>(entries.size());
    if (t.empty() && count == announced) continue;  // blank lines after the last entry
    if (t.empty()) throw ParameterError(at + ": a blank line among the entries");
    if (t[0] == '%') throw ParameterError(at + ": a comment among the entries");
    // each line whole: "1 1" (no value), "1 1 1.5D+03" or extra fields are refused
    const std::vector<std::string> f = fields(t);
    if (announced < 0) {
      long long rows = 0, cols = 0;
      if (f.size() != 3 || !parse_whole(f[0], rows) || !parse_whole(f[1], cols) ||
          !parse_whole(f[2], announced))
        throw ParameterError(at + ": the size line must be 'rows columns entries', got '" +
                             printable(t) + "'");
      if (rows != n || cols != n)
        throw ParameterError(at + ": the size line gives " + printable(f[0]) + " × " +
                             printable(f[1]) + ", but dofs.txt lists " + std::to_string(n) +
                             " dofs: the matrix must be " + std::to_string(n) + " × " +
                             std::to_string(n) + " (a row and a column per dof)");
      const long long nn = static_cast<long long>(n);
      const long long room = (file.bytes_left() + 1) / kMinEntryBytes;
      const std::string announces =
          at + ": the size line announces " + printable(f[2]) + " entries, ";
      if (symmetric && announced > nn * (nn + 1) / 2)
        throw ParameterError(announces + "more than the " + std::to_string(nn * (nn + 1) / 2) +
                             " of the lower triangle of a " + std::to_string(n) + " × " +
                             std::to_string(n) + " matrix");
      if (announced > nn * nn)
        throw ParameterError(announces + "more than the " + std::to_string(nn * nn) + " of a " +
                             std::to_string(n) + " × " + std::to_string(n) + " matrix");
      if (announced > kMaxEntries)
        throw ParameterError(announces + "more than " + std::to_string(kMaxEntries) +
                             ", the most a file may hold (both triangles must fit Eigen's 32-bit "
                             "index)");
      // room for what the rest of the file can hold: a count beyond it is refused at the end,
      // with the count of the entries there are
      entries.reserve(static_cast<std::size_t>(std::min(announced, room)));
      continue;
    }
    if (f.size() != 3)
      throw ParameterError(at + ": expected 'row column value', got '" + printable(t) + "'");
    if (count == announced)
      throw ParameterError(at + ": more entries than the " + std::to_string(announced) +
                           " the size line announces");
    long long i = 0, j = 0;
    if (!parse_whole(f[0], i) || !parse_whole(f[1], j) || i < 1 || i > n || j < 1 || j > n)
      throw ParameterError(at + ": entry (" + printable(f[0]) + ", " + printable(f[1]) +
                           ") lies outside the " + std::to_string(n) + " × " + std::to_string(n) +
                           " matrix (rows and columns are whole numbers from 1)");
    if (symmetric && i < j)
      throw ParameterError(at + ": entry (" + std::to_string(i) + ", " + std::to_string(j) +
                           ") lies above the diagonal; a symmetric file holds the lower "
                           "triangle (row >= column)");
    double v = 0.0;
    std::string why;
    if (!parse_number(f[2], v, why))
      throw ParameterError(at + ": value '" + printable(f[2]) + "' " + why);
    if (!std::isfinite(v))
      throw ParameterError(at + ": value " + exact_text(v) + ": every entry must be finite");
    if (std::abs(v) > scale) {
      scale = std::abs(v);
      scale_line = file.number();
    }
    entries.push_back({static_cast<int>(i - 1), static_cast<int>(j - 1), v, file.number()});
  }
  if (announced < 0) throw ParameterError(where + ": no size line");
  if (static_cast<long long>(entries.size()) != announced)
    throw ParameterError(where + ": the size line announces " + std::to_string(announced) +
                         " entries, the file has " + std::to_string(entries.size()));
  if (!scale_ok(scale))
    throw ParameterError(where + " line " + std::to_string(scale_line) + ": |entry| " +
                         exact_text(scale) + " is the largest; " + kScaleRule);
  // each entry once: setFromTriplets would sum a repeated one silently
  std::sort(entries.begin(), entries.end(), [](const MarketEntry& a, const MarketEntry& b) {
    return std::tie(a.col, a.row, a.line) < std::tie(b.col, b.row, b.line);
  });
  for (std::size_t k = 1; k < entries.size(); ++k)
    if (entries[k].row == entries[k - 1].row && entries[k].col == entries[k - 1].col)
      throw ParameterError(where + " line " + std::to_string(entries[k].line) + ": entry (" +
                           std::to_string(entries[k].row + 1) + ", " +
                           std::to_string(entries[k].col + 1) + ") given twice (first on line " +
                           std::to_string(entries[k - 1].line) + ")");
  std::vector<Eigen::Triplet<double>> t;
  t.reserve(symmetric ? 2 * entries.size() : entries.size());
  for (const MarketEntry& e : entries) {
    t.emplace_back(e.row, e.col, e.value);
    if (symmetric && e.row != e.col) t.emplace_back(e.col, e.row, e.value);
  }
  std::vector<MarketEntry>().swap(entries);
  SparseMatrixd a(n, n);
  a.setFromTriplets(t.begin(), t.end());
  if (!symmetric) {
    // symmetric to rounding, entry by entry, then made exactly so
    const SparseMatrixd at = a.transpose();
    const SparseMatrixd asym = a - at;
    const double worst = asym.nonZeros() ? asym.coeffs().cwiseAbs().maxCoeff() : 0.0;
    if (worst > 1e-12 * scale)
      throw ParameterError(where + ": not symmetric (max |A − Aᵀ| = " + exact_text(worst) +
                           " against max |A| = " + exact_text(scale) + ")");
    a = 0.5 * (a + at);
  }
  a.prune(0.0);
  a.makeCompressed();
  return a;
}

/// The node ids of frame_a.txt or frame_b.txt: at least one, each once.
std::vector<int> read_node_set(const std::string& path, const std::string& frame,
                               const std::string& owner) {
  TextFile file(path, owner);
  std::vector<int> out;
  std::map<int, long long> first;
  for (const DataLine& line : data_lines(file)) {
    const std::string at = file.where() + " line " + std::to_string(line.number);
    for (const std::string& f : fields(line.text)) {
      const int id = node_id(f, at);
      const auto [it, fresh] = first.emplace(id, line.number);
      if (!fresh)
        throw ParameterError(at + ": node " + std::to_string(id) + " listed twice (first on line " +
                             std::to_string(it->second) + ")");
      out.push_back(id);
    }
  }
  if (out.empty())
    throw ParameterError(file.where() + ": lists no node; give " + frame +
                         "'s node ids, separated by commas, blanks or lines");
  return out;
}

/// The checks of an FeModel that every source shares (files or a program): sizes, the dof map,
/// finite coordinates within kMaxCoordinate, finite and symmetric matrices of a usable scale.
void check_fe_model(const FeModel& fe, const std::string& owner) {
  const auto n = static_cast<Eigen::Index>(fe.dofs.size());
  if (n == 0) throw ParameterError(owner + ": the dof map is empty");
  for (const auto& [a, name] : {std::pair{&fe.M, "mass"}, std::pair{&fe.K, "stiffness"}})
    if (a->rows() != n || a->cols() != n)
      throw ParameterError(owner + ": the " + name + " matrix is " + std::to_string(a->rows()) +
                           " × " + std::to_string(a->cols()) + ", the dof map has " +
                           std::to_string(n) + " dofs");
  for (const auto& [id, x] : fe.nodes)
    for (int k = 0; k < 3; ++k)
      if (!(std::abs(x(k)) <= kMaxCoordinate))
        throw ParameterError(owner + ": node " + std::to_string(id) + "'s " + "xyz"[k] +
                             " must be a finite number of metres from -1e6 to 1e6, got " +
                             exact_text(x(k)));
  std::set<std::pair<int, int>> seen;
  for (const FeModel::Dof& d : fe.dofs) {
    const std::string dof = std::to_string(d.node) + "." + std::to_string(d.direction);
    if (d.direction < 1 || d.direction > 6)
      throw ParameterError(owner + ": dof " + dof + ": direction must be 1 to 6");
    if (!fe.nodes.count(d.node))
      throw ParameterError(owner + ": dof " + dof + ": node " + std::to_string(d.node) +
                           " has no coordinates");
    if (!seen.insert({d.node, d.direction}).second)
      throw ParameterError(owner + ": dof " + dof + " given twice");
  }
  for (const auto& [a, name] : {std::pair{&fe.M, "mass"}, std::pair{&fe.K, "stiffness"}}) {
    double scale = 0.0;
    for (int c = 0; c < a->outerSize(); ++c)
      for (SparseMatrixd::InnerIterator it(*a, c); it; ++it) {
        if (!std::isfinite(it.value()))
          throw ParameterError(owner + ": the " + name + " matrix's entry (" +
                               std::to_string(it.row() + 1) + ", " + std::to_string(c + 1) +
                               ") is " + exact_text(it.value()) + ": every entry must be finite");
        scale = std::max(scale, std::abs(it.value()));
      }
    if (!scale_ok(scale))
      throw ParameterError(owner + ": the " + name + " matrix's largest |entry| is " +
                           exact_text(scale) + "; " + kScaleRule);
    const SparseMatrixd asym = *a - SparseMatrixd(a->transpose());
    const double worst = asym.nonZeros() ? asym.coeffs().cwiseAbs().maxCoeff() : 0.0;
    if (worst > 1e-12 * scale)
      throw ParameterError(owner + ": the " + name + " matrix is not symmetric (max |A − Aᵀ| = " +
                           exact_text(worst) + " against max |A| = " + exact_text(scale) + ")");
  }
}

/// ε_ijk
double levi_civita(int i, int j, int k) {
  return static_cast<double>((i - j) * (j - k) * (k - i)) / 2.0;
}

}  // namespace

FeModel read_fe_model(const std::string& folder, const std::string& owner) {
  FeModel fe;
  const std::string dir = folder.empty() ? std::string(".") : folder;
  {
    std::error_code ec;
    const auto s = std::filesystem::status(dir, ec);
    if (!std::filesystem::exists(s))
      throw ParameterError(owner + ": " + printable(dir) + ": no such folder");
    if (!std::filesystem::is_directory(s))
      throw ParameterError(owner + ": " + printable(dir) +
                           ": is not a folder; give the folder that holds mass.mtx, "
                           "stiffness.mtx, dofs.txt, nodes.txt, frame_a.txt and frame_b.txt");
  }
  // the text files first: their counts bound the matrices' sizes, which are checked against
  // them before anything of those sizes is allocated
  {
    TextFile file(dir + "/nodes.txt", owner);
    std::map<int, long long> first;
    for (const DataLine& line : data_lines(file)) {
      const std::string at = file.where() + " line " + std::to_string(line.number);
      const auto f = fields(line.text);
      if (f.size() != 4)
        throw ParameterError(at + ": expected 'id, x, y, z', got '" + printable(line.text) + "'");
      const int id = node_id(f[0], at);
      Vec3d x;
      for (int k = 0; k < 3; ++k) {
        double v = 0.0;
        std::string why;
        if (!parse_number(f[k + 1], v, why))
          throw ParameterError(at + ": node " + std::to_string(id) + "'s " + "xyz"[k] + " '" +
                               printable(f[k + 1]) + "' " + why);
        if (!(std::abs(v) <= kMaxCoordinate))
          throw ParameterError(at + ": node " + std::to_string(id) + "'s " + "xyz"[k] +
                               " must be a finite number of metres from -1e6 to 1e6, got " +
                               printable(f[k + 1]));
        x(k) = v;
      }
      const auto [it, fresh] = first.emplace(id, line.number);
      if (!fresh)
        throw ParameterError(at + ": node " + std::to_string(id) + " given twice (first on line " +
                             std::to_string(it->second) + ")");
      fe.nodes.emplace(id, x);
    }
    if (fe.nodes.empty())
      throw ParameterError(file.where() + ": holds no node line ('id, x, y, z')");
  }
  {
    TextFile file(dir + "/dofs.txt", owner);
    std::map<std::pair<int, int>, long long> first;
    for (const DataLine& line : data_lines(file)) {
      const std::string at = file.where() + " line " + std::to_string(line.number);
      const auto dot = line.text.find('.');
      if (dot == std::string::npos)
        throw ParameterError(at + ": expected 'node.direction' (e.g. 12.3), got '" +
                             printable(line.text) + "'");
      const int node = node_id(trim(line.text.substr(0, dot)), at);
      const std::string direction = trim(line.text.substr(dot + 1));
      long long d = 0;
      if (!parse_whole(direction, d) || d < 1 || d > 6)
        throw ParameterError(at + ": direction " + printable(direction) +
                             " (1..3 translate along x, y, z; 4..6 rotate about them)");
      if (!fe.nodes.count(node))
        throw ParameterError(at + ": node " + std::to_string(node) + " is not in nodes.txt");
      const auto [it, fresh] = first.emplace(std::pair{node, static_cast<int>(d)}, line.number);
      if (!fresh)
        throw ParameterError(at + ": dof " + std::to_string(node) + "." + std::to_string(d) +
                             " given twice (first on line " + std::to_string(it->second) + ")");
      fe.dofs.push_back({node, static_cast<int>(d)});
    }
    if (fe.dofs.empty())
      throw ParameterError(file.where() + ": lists no dof ('node.direction' per matrix row)");
  }
  // at most 6 dofs per node of an int-indexed map: n fits an int
  const int n = static_cast<int>(fe.dofs.size());
  fe.M = read_matrix(dir + "/mass.mtx", n, owner);
  fe.K = read_matrix(dir + "/stiffness.mtx", n, owner);
  fe.frame_a = read_node_set(dir + "/frame_a.txt", "frame_a", owner);
  fe.frame_b = read_node_set(dir + "/frame_b.txt", "frame_b", owner);
  return fe;
}

void write_fe_model(const FeModel& fe, const std::string& folder) {
  std::error_code ec;
  const auto s = std::filesystem::status(folder, ec);
  if (std::filesystem::exists(s) && !std::filesystem::is_directory(s))
    throw WriteError(printable(folder) + ": exists and is not a folder");
  std::filesystem::create_directories(folder, ec);
  if (ec) throw WriteError(printable(folder) + ": cannot create the folder: " + ec.message());
  auto matrix = [&](const SparseMatrixd& a, const std::string& file) {
    // the lower triangle, 17 significant digits: reading it back gives every double exactly
    long long count = 0;
    for (int c = 0; c < a.outerSize(); ++c)
      for (SparseMatrixd::InnerIterator it(a, c); it; ++it) count += it.row() >= c;
    std::string out = "%%MatrixMarket matrix coordinate real symmetric\n" +
                      std::to_string(a.rows()) + " " + std::to_string(a.cols()) + " " +
                      std::to_string(count) + "\n";
    char entry[80];
    for (int c = 0; c < a.outerSize(); ++c)
      for (SparseMatrixd::InnerIterator it(a, c); it; ++it)
        if (it.row() >= c) {
          std::snprintf(entry, sizeof entry, "%ld %d %.17g\n", static_cast<long>(it.row() + 1),
                        c + 1, it.value());
          out += entry;
        }
    write_output_file(folder + "/" + file, out);
  };
  matrix(fe.M, "mass.mtx");
  matrix(fe.K, "stiffness.mtx");
  std::ostringstream dofs, nodes, a, b;
  for (const FeModel::Dof& d : fe.dofs) dofs << d.node << "." << d.direction << "\n";
  nodes << std::setprecision(17);
  for (const auto& [id, x] : fe.nodes)
    nodes << id << ", " << x(0) << ", " << x(1) << ", " << x(2) << "\n";
  for (int n : fe.frame_a) a << n << "\n";
  for (int n : fe.frame_b) b << n << "\n";
  write_output_file(folder + "/dofs.txt", dofs.str());
  write_output_file(folder + "/nodes.txt", nodes.str());
  write_output_file(folder + "/frame_a.txt", a.str());
  write_output_file(folder + "/frame_b.txt", b.str());
}

std::shared_ptr<const FlexibleData> fe_body_data(const FeModel& fe, const RayleighDamping& damping,
                                                 const std::string& owner) {
  check_fe_model(fe, owner);
  const int n = static_cast<int>(fe.dofs.size());
  if (fe.frame_a.empty() || fe.frame_b.empty())
    throw ParameterError(owner + ": frame_a and frame_b need at least one node each (" +
                         std::to_string(fe.frame_a.size()) + " and " +
                         std::to_string(fe.frame_b.size()) + ")");
  std::set<int> on_a, on_b;
  for (int id : fe.frame_a) {
    if (!fe.nodes.count(id))
      throw ParameterError(owner + ": frame_a's node " + std::to_string(id) +
                           " is not in nodes.txt");
    on_a.insert(id);
  }
  Vec3d p_b = Vec3d::Zero();
  for (int id : fe.frame_b) {
    if (!fe.nodes.count(id))
      throw ParameterError(owner + ": frame_b's node " + std::to_string(id) +
                           " is not in nodes.txt");
    if (on_a.count(id))
      throw ParameterError(owner + ": node " + std::to_string(id) +
                           " belongs to both frame_a and frame_b");
    if (on_b.insert(id).second) p_b += fe.nodes.at(id);
  }
  p_b /= static_cast<double>(on_b.size());

  // rigid-body modes of the coordinates: unit translations, unit rotations about frame_a's origin
  Eigen::MatrixXd R_t = Eigen::MatrixXd::Zero(n, 3), R_w = Eigen::MatrixXd::Zero(n, 3);
  bool rotations = false;
  for (int i = 0; i < n; ++i) {
    const FeModel::Dof& d = fe.dofs[i];
    const Vec3d& x = fe.nodes.at(d.node);
    if (d.direction <= 3) {
      const int l = d.direction - 1;
      R_t(i, l) = 1.0;
      for (int k = 0; k < 3; ++k) R_w(i, k) = Vec3d::Unit(k).cross(x)(l);
    } else {
      rotations = true;
      R_w(i, d.direction - 4) = 1.0;
    }
  }
  // the stiffness must not resist them: free-free, in these coordinates
  {
    Eigen::MatrixXd R(n, 6);
    R << R_t, R_w;
    const double k_scale = Eigen::VectorXd(fe.K.diagonal()).cwiseAbs().maxCoeff();
    const Eigen::MatrixXd KR = fe.K * R;
    for (int c = 0; c < 6; ++c) {
      const double length = c < 3 ? 1.0 : std::max(1e-300, R.col(c).cwiseAbs().maxCoeff());
      if (KR.col(c).cwiseAbs().maxCoeff() > 1e-7 * k_scale * length)
        throw ParameterError(owner + ": stiffness.mtx resists a rigid " +
                             (c < 3 ? "translation along " : "rotation about ") +
                             std::string(1, "xyz"[c % 3]) +
                             " (|K·r| = " + exact_text(KR.col(c).cwiseAbs().maxCoeff()) +
                             " against K's diagonal " + exact_text(k_scale) +
                             "): export the free-free matrices (no boundary conditions) with "
                             "nodes.txt in the same " +
                             "coordinates (docs/fe-import.md)");
    }
  }

  // T: full dofs -> q (the other nodes' dofs in file order, then u_b, θ_b); frame_a's rows zero
  std::vector<int> interior;
  for (int i = 0; i < n; ++i)
    if (!on_a.count(fe.dofs[i].node) && !on_b.count(fe.dofs[i].node)) interior.push_back(i);
  const int ni = static_cast<int>(interior.size()), nq = ni + 6;
  std::vector<Eigen::Triplet<double>> t;
  for (int k = 0; k < ni; ++k) t.emplace_back(interior[k], k, 1.0);
  for (int i = 0; i < n; ++i) {
    const FeModel::Dof& d = fe.dofs[i];
    if (!on_b.count(d.node)) continue;
    if (d.direction <= 3) {
      // u = u_b + θ_b × r: u_l = u_b,l + Σ ε_lkm·θ_k·r_m
      const int l = d.direction - 1;
      const Vec3d r = fe.nodes.at(d.node) - p_b;
      t.emplace_back(i, ni + l, 1.0);
      for (int k = 0; k < 3; ++k) {
        double c = 0.0;
        for (int m = 0; m < 3; ++m) c += levi_civita(l, k, m) * r(m);
        if (c != 0.0) t.emplace_back(i, ni + 3 + k, c);
      }
    } else {
      t.emplace_back(i, ni + 3 + (d.direction - 4), 1.0);
    }
  }
  SparseMatrixd T(n, nq);
  T.setFromTriplets(t.begin(), t.end());
  const SparseMatrixd Tt = T.transpose();

  auto data = std::make_shared<FlexibleData>();
  FlexibleInvariants& I = data->inv;
  I.n = nq;
  I.mff = Tt * fe.M * T;
  I.K = Tt * fe.K * T;
  const Eigen::MatrixXd MR_t = fe.M * R_t, MR_w = fe.M * R_w;
  // m, Ū and the inertia tensor about frame_a's origin from the rigid-body modes
  I.m = R_t.col(0).dot(MR_t.col(0));
  if (!(I.m > 0.0))
    throw ParameterError(owner + ": mass.mtx gives a mass of " + exact_text(I.m) + " kg");
  {
    // a rigid translation carries the same mass along each axis, and no force across
    const Mat3d mt = R_t.transpose() * MR_t;
    const double off = (mt - I.m * Mat3d::Identity()).cwiseAbs().maxCoeff();
    if (off > 1e-10 * I.m)
      throw ParameterError(owner +
                           ": mass.mtx moves the mass of a rigid translation unevenly "
                           "(R_tᵀ·M·R_t = diag(" +
                           exact_text(mt(0, 0)) + ", " + exact_text(mt(1, 1)) + ", " +
                           exact_text(mt(2, 2)) + ") kg, off by " + exact_text(off) +
                           "): every node needs its translations in all three directions");
  }
  const Mat3d C = R_t.transpose() * MR_w;  // C_kj = e_k·(e_j × Ū) = ε_kjm·Ū_m
  for (int m = 0; m < 3; ++m) {
    double u = 0.0;
    for (int k = 0; k < 3; ++k)
      for (int j = 0; j < 3; ++j) u += 0.5 * levi_civita(k, j, m) * C(k, j);
    I.U(m) = u;
  }
  const Mat3d J = R_w.transpose() * MR_w;
  I.Ukl = 0.5 * J.trace() * Mat3d::Identity() - J;  // J = tr(Ū_kl)·I − Ū_kl, J_r = 0
  I.Sbar = (Tt * MR_t).transpose();
  const Eigen::MatrixXd W = (Tt * MR_w).transpose();  // rows: ∫ρ·(e_k × ū0)·S (+ rotary)
  // the antisymmetric part of ŪS_kl from W: B_ml = ½·Σ_n ε_mln·W_n
  std::array<Eigen::RowVectorXd, 9> B;
  for (int m = 0; m < 3; ++m)
    for (int l = 0; l < 3; ++l) {
      B[3 * m + l] = Eigen::RowVectorXd::Zero(nq);
      for (int k = 0; k < 3; ++k)
        if (levi_civita(m, l, k) != 0.0) B[3 * m + l] += 0.5 * levi_civita(m, l, k) * W.row(k);
    }

  // nodal data: each node's translational dofs
  std::map<int, std::array<int, 3>> trans;
  for (int i = 0; i < n; ++i) {
    const FeModel::Dof& d = fe.dofs[i];
    auto it = trans.emplace(d.node, std::array<int, 3>{-1, -1, -1}).first;
    if (d.direction <= 3) it->second[d.direction - 1] = i;
  }
  std::array<SparseMatrixd, 9> S_full;
  std::array<Eigen::RowVectorXd, 9> US_sym;
  if (!rotations) {
    // solid elements: M = m_ab ⊗ I₃, checked; then every invariant is exact
    for (const auto& [node, idx] : trans)
      for (int d = 0; d < 3; ++d)
        if (idx[d] < 0)
          throw ParameterError(owner + ": node " + std::to_string(node) + " has no dof " +
                               std::to_string(node) + "." + std::to_string(d + 1) +
                               ": a node of solid elements needs all three translations");
    auto diagonal = [&](int i) { return std::abs(fe.M.coeff(i, i)); };
    std::vector<std::vector<Eigen::Triplet<double>>> s(9);
    for (int c = 0; c < fe.M.outerSize(); ++c)
      for (SparseMatrixd::InnerIterator it(fe.M, c); it; ++it) {
        const FeModel::Dof &di = fe.dofs[it.row()], &dj = fe.dofs[c];
        const auto &a_idx = trans.at(di.node), &b_idx = trans.at(dj.node);
        // every stored entry against the x–x one, and each x–x one against y–y and z–z
        const double scale = 1e-10 * std::sqrt(diagonal(a_idx[0]) * diagonal(b_idx[0]));
        auto refuse = [&](int d, int e, double got, double expected) {
          throw ParameterError(
              owner + ": mass.mtx is not that of solid elements (one shape function per node for " +
              "x, y and z): M(" + std::to_string(di.node) + "." + std::to_string(d) + ", " +
              std::to_string(dj.node) + "." + std::to_string(e) + ") = " + exact_text(got) +
              " against " + exact_text(expected) + "; export without constraints or *TRANSFORM " +
              "(docs/fe-import.md)");
        };
        const double xx = fe.M.coeff(a_idx[0], b_idx[0]);
        const double expected = di.direction == dj.direction ? xx : 0.0;
        if (std::abs(it.value() - expected) > scale)
          refuse(di.direction, dj.direction, it.value(), expected);
        if (di.direction != 1 || dj.direction != 1) continue;
        for (int d = 1; d < 3; ++d) {
          const double same = fe.M.coeff(a_idx[d], b_idx[d]);
          if (std::abs(same - xx) > scale) refuse(d + 1, d + 1, same, xx);
        }
        // the scalar block m_ab at (a_k, b_l) for every pair of directions
        for (int k = 0; k < 3; ++k)
          for (int l = 0; l < 3; ++l) s[3 * k + l].emplace_back(a_idx[k], b_idx[l], it.value());
      }
    for (int kl = 0; kl < 9; ++kl) {
      S_full[kl].resize(n, n);
      S_full[kl].setFromTriplets(s[kl].begin(), s[kl].end());
    }
    // ŪS_kl = ∫ρ·x_k·S_l = Σ_a x_a,k · (row of dof (a, l) of M)
    for (int k = 0; k < 3; ++k)
      for (int l = 0; l < 3; ++l) {
        Eigen::VectorXd d = Eigen::VectorXd::Zero(n);
        for (const auto& [node, idx] : trans)
          if (idx[l] >= 0) d(idx[l]) = fe.nodes.at(node)(k);
        US_sym[3 * k + l] = (Tt * (fe.M * d)).transpose();
      }
  } else {
    // nodes with rotations: the second-order terms from lumped nodal masses (HRZ)
    double diagonal_sum = 0.0;
    for (const auto& [node, idx] : trans)
      for (int r : idx)
        if (r >= 0) diagonal_sum += fe.M.coeff(r, r);
    std::vector<std::vector<Eigen::Triplet<double>>> s(9);
    std::array<Eigen::VectorXd, 9> us;
    us.fill(Eigen::VectorXd::Zero(n));
    for (const auto& [node, idx] : trans) {
      double share = 0.0;
      for (int r : idx)
        if (r >= 0) share += fe.M.coeff(r, r);
      const double m_a = I.m * share / diagonal_sum;
      const Vec3d& x = fe.nodes.at(node);
      for (int k = 0; k < 3; ++k)
        for (int l = 0; l < 3; ++l)
          if (idx[k] >= 0 && idx[l] >= 0) {
            s[3 * k + l].emplace_back(idx[k], idx[l], m_a);
            us[3 * k + l](idx[l]) = m_a * x(k);
          }
    }
    for (int kl = 0; kl < 9; ++kl) {
      S_full[kl].resize(n, n);
      S_full[kl].setFromTriplets(s[kl].begin(), s[kl].end());
      US_sym[kl] = (Tt * us[kl]).transpose();
    }
  }
  for (int k = 0; k < 3; ++k)
    for (int l = 0; l < 3; ++l) {
      // symmetric part from the nodal sums, antisymmetric from the rigid rotations (exact)
      I.US[3 * k + l] = 0.5 * (US_sym[3 * k + l] + US_sym[3 * l + k]) + B[3 * k + l];
      I.Skl[3 * k + l] = Tt * S_full[3 * k + l] * T;
    }
  I.Gr = Eigen::MatrixXd::Zero(3, nq);
  for (const double a : {damping.alpha1, damping.alpha2})
    if (!(a >= 0.0) || !std::isfinite(a))
      throw ParameterError(owner + ".damping: alpha1 and alpha2 must be finite and >= 0 (" +
                           exact_text(a) + ")");
  data->C = damping.alpha1 * I.mff + damping.alpha2 * I.K;
  data->p0_b = p_b;
  data->u_b = {ni, ni + 1, ni + 2};
  data->theta_b = {ni + 3, ni + 4, ni + 5};
  data->exact_torque_port = true;
  {
    // frame_b's six dofs must each move some node: one solid node, or nodes on a line, carry
    // no rotation about it
    const SparseMatrixd Tb = T.rightCols(6);  // sparse: T is n × (n − clamped)
    const Eigen::Matrix<double, 6, 6> G = Eigen::MatrixXd(Tb.transpose() * Tb);
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 6, 6>> g(G);
    if (!(g.eigenvalues()(0) > 1e-12 * g.eigenvalues()(5)))
      throw ParameterError(owner + ": frame_b's " + std::to_string(on_b.size()) +
                           " nodes do not fix all six of its dofs (a single node of solid " +
                           "elements, or nodes on one line, carry no rotation about it)");
    auto positive_definite = [](const SparseMatrixd& a) {
      Eigen::SimplicialLDLT<SparseMatrixd> ldlt(a);
      if (ldlt.info() != Eigen::Success) return false;
      const Eigen::VectorXd d = ldlt.vectorD();
      return d.minCoeff() > 1e-13 * d.cwiseAbs().maxCoeff();
    };
    if (!positive_definite(I.K))
      throw ParameterError(owner + ": the stiffness with frame_a's " + std::to_string(on_a.size()) +
                           " nodes clamped is not positive definite: does frame_a hold the body "
                           "(a face of a solid, not a single node), and has the mesh no "
                           "zero-energy modes?");
    if (!positive_definite(I.mff))
      throw ParameterError(owner +
                           ": the mass matrix with frame_a clamped is singular (reduced "
                           "integration of the mass, such as CalculiX's C3D20R, does that: use "
                           "C3D20)");
  }
  data->prepare(owner);
  return data;
}

std::string describe_fe_data(const FeModel& fe, const FlexibleData& data) {
  bool rotations = false;
  for (const FeModel::Dof& d : fe.dofs) rotations = rotations || d.direction > 3;
  std::ostringstream s;
  s << std::setprecision(12) << fe.nodes.size() << " nodes, " << fe.dofs.size() << " dofs ("
    << (rotations ? "with rotations: second-order inertia terms lumped"
                  : "translations only: every invariant exact")
    << "), frame_a " << std::set<int>(fe.frame_a.begin(), fe.frame_a.end()).size()
    << " nodes clamped, frame_b " << std::set<int>(fe.frame_b.begin(), fe.frame_b.end()).size()
    << " nodes rigid at (" << data.p0_b(0) << ", " << data.p0_b(1) << ", " << data.p0_b(2)
    << ") m; mass = " << data.inv.m << " kg, centre of mass at (" << data.inv.U(0) / data.inv.m
    << ", " << data.inv.U(1) / data.inv.m << ", " << data.inv.U(2) / data.inv.m << ") m";
  return s.str();
}

FeModel beam_fe_model(const BeamSpec& b) {
  if (b.nelm < 1 || b.nelm > 10000)
    throw ParameterError("beam.nelm: must be a whole number from 1 to 10000, got " +
                         std::to_string(b.nelm));
  const int nodes = b.nelm + 1, n = 6 * nodes;
  std::vector<Eigen::Triplet<double>> m, k;
  for (int j = 1; j <= b.nelm; ++j) {
    const BeamElementInvariants e = beam_element_invariants(b, j);
    const int first = 6 * (j - 1);
    for (int r = 0; r < 12; ++r)
      for (int c = 0; c < 12; ++c) {
        if (e.mff(r, c) != 0.0) m.emplace_back(first + r, first + c, e.mff(r, c));
        if (e.K(r, c) != 0.0) k.emplace_back(first + r, first + c, e.K(r, c));
      }
  }
  FeModel fe;
  fe.M.resize(n, n);
  fe.K.resize(n, n);
  fe.M.setFromTriplets(m.begin(), m.end());
  fe.K.setFromTriplets(k.begin(), k.end());
  // symmetric to the last bit, as the files store one triangle
  fe.M = 0.5 * (fe.M + SparseMatrixd(fe.M.transpose()));
  fe.K = 0.5 * (fe.K + SparseMatrixd(fe.K.transpose()));
  for (int a = 1; a <= nodes; ++a) {
    fe.nodes[a] = Vec3d(b.L * (a - 1) / b.nelm, 0.0, 0.0);
    for (int d = 1; d <= 6; ++d) fe.dofs.push_back({a, d});
  }
  fe.frame_a = {1};
  fe.frame_b = {nodes};
  return fe;
}

struct FeBody::Built {
  FlexibleBody::Params body;
  std::vector<std::string> notes;
};

namespace {

FeBody::Built build_fe_body(const std::string& name, const FeModel& fe, const FeBody::Params& p) {
  FeBody::Built out;
  auto full = fe_body_data(fe, p.damping, name);
  out.notes.push_back(name + ": FE body, " + describe_fe_data(fe, *full));
  out.body.data = full;
  out.body.start = p.start;
  if (p.modes == 0 && p.f_max == 0.0) return out;
  const ModalBasis basis =
      craig_bampton_basis(*full, mode_selection(p.modes, p.f_max, p.mode_tol, name), name);
  out.notes.push_back(modal_note(name, basis));
  out.body.data = reduce_to_modes(*full, basis, name);
  return out;
}

}  // namespace

FeBody::FeBody(const std::string& name, const Params& p)
    : FeBody(name, build_fe_body(name, read_fe_model(p.folder, name), p)) {}

FeBody::FeBody(const std::string& name, const FeModel& fe, const Params& p)
    : FeBody(name, build_fe_body(name, fe, p)) {}

FeBody::FeBody(const std::string& name, Built built)
    : FlexibleBody(name, built.body), notes_(std::move(built.notes)) {}

void FeBody::describe(std::vector<std::string>& lines) const {
  lines.insert(lines.end(), notes_.begin(), notes_.end());
}

std::string FeBody::large_rotation_remedy(int needed) const {
  (void)needed;
  return "an FE body is linear in its frame_a: connect several bodies in a chain, or mesh the "
         "part as shorter bodies";
}

}  // namespace flexframe
