#include "daasim/airspace/model.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <map>
#include <optional>
#include <set>

#include "daasim/core/error.h"
#include "daasim/core/files.h"

namespace daasim::airspace {
namespace {

// Limits that keep hostile input from asking for huge allocations.
constexpr int kMaxVariables = 512;
constexpr int kMaxBins = 4096;
constexpr double kMaxTableEntries = 5e7;

struct Line {
  int number = 0;  // 1-based
  std::string_view text;
};

struct Section {
  int header_line = 0;
  std::vector<Line> lines;  // its non-blank lines
};

std::string_view Trim(std::string_view s) {
  const auto is_space = [](char c) {
    return c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\v' || c == '\f';
  };
  while (!s.empty() && is_space(s.front())) s.remove_prefix(1);
  while (!s.empty() && is_space(s.back())) s.remove_suffix(1);
  return s;
}

class Parser {
 public:
  explicit Parser(std::string_view where) : where_(where) {}

  std::string At(int line) const { return where_ + ":" + std::to_string(line); }

  [[noreturn]] void Fail(int line, const std::string& what, std::string_view value) const {
    throw Error(what, std::string(value), At(line));
  }

  std::map<std::string, Section> Split(std::string_view text) const {
    std::map<std::string, Section> sections;
    Section* current = nullptr;
    int number = 0;
    size_t pos = 0;
    while (pos <= text.size()) {
      const size_t end = std::min(text.find('\n', pos), text.size());
      const std::string_view raw = text.substr(pos, end - pos);
      pos = end + 1;
      ++number;
      const std::string_view line = Trim(raw);
      if (line.empty()) {
        if (end == text.size()) break;
        continue;
      }
      if (line.front() == '#') {
        const std::string name(Trim(line.substr(1)));
        if (!kKnown.contains(name)) {
          Fail(number,
               "unknown section; expected one of labels_initial, G_initial, r_initial, "
               "N_initial, labels_transition, G_transition, r_transition, N_transition, "
               "boundaries, resample_rates",
               name);
        }
        if (sections.contains(name)) Fail(number, "section given twice", name);
        current = &sections[name];
        current->header_line = number;
      } else {
        if (!current) Fail(number, "text before the first '# section' line", line);
        current->lines.push_back({number, line});
      }
      if (end == text.size()) break;
    }
    return sections;
  }

  const Section& Need(const std::map<std::string, Section>& s, const std::string& name,
                      int line_for_error) const {
    const auto it = s.find(name);
    if (it == s.end()) Fail(line_for_error, "missing section '# " + name + "'", "");
    if (it->second.lines.empty()) {
      Fail(it->second.header_line, "section '# " + name + "' is empty", "");
    }
    return it->second;
  }

  static std::vector<std::string_view> Tokens(std::string_view line) {
    std::vector<std::string_view> out;
    size_t i = 0;
    while (i < line.size()) {
      while (i < line.size() && (line[i] == ' ' || line[i] == '\t' || line[i] == ',')) ++i;
      size_t j = i;
      while (j < line.size() && line[j] != ' ' && line[j] != '\t' && line[j] != ',') ++j;
      if (j > i) out.push_back(line.substr(i, j - i));
      i = j;
    }
    return out;
  }

  double Number(const Line& line, std::string_view token) const {
    double v = 0;
    const char* first = token.data();
    const char* last = token.data() + token.size();
    if (!token.empty() && *first == '+') ++first;
    const auto [ptr, ec] = std::from_chars(first, last, v);
    if (ec != std::errc() || ptr != last || !std::isfinite(v)) {
      Fail(line.number, "malformed number (expected a finite decimal)", token);
    }
    return v;
  }

  int Integer(const Line& line, std::string_view token, int lo, int hi) const {
    const double v = Number(line, token);
    if (v != std::floor(v) || v < lo || v > hi) {
      Fail(line.number,
           "must be an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]", token);
    }
    return static_cast<int>(v);
  }

  std::vector<std::string> Labels(const Section& s) const {
    if (s.lines.size() != 1) Fail(s.lines[1].number, "labels must be on one line", "");
    std::vector<std::string> labels;
    std::string_view rest = s.lines[0].text;
    while (true) {
      const size_t comma = rest.find(',');
      std::string_view item = Trim(rest.substr(0, comma));
      if (item.size() >= 2 && item.front() == '"' && item.back() == '"') {
        item = item.substr(1, item.size() - 2);
      }
      if (item.empty()) Fail(s.lines[0].number, "empty label", s.lines[0].text);
      labels.emplace_back(item);
      if (comma == std::string_view::npos) break;
      rest = rest.substr(comma + 1);
    }
    if (static_cast<int>(labels.size()) > kMaxVariables) {
      Fail(s.lines[0].number, "too many variables (at most " + std::to_string(kMaxVariables) + ")",
           std::to_string(labels.size()));
    }
    std::set<std::string> seen;
    for (const std::string& l : labels) {
      if (!seen.insert(l).second) Fail(s.lines[0].number, "label given twice", l);
    }
    return labels;
  }

  // The parents of each variable from the n x n adjacency matrix (row i, column j: i -> j).
  std::vector<std::vector<int>> Graph(const Section& s, int n) const {
    if (static_cast<int>(s.lines.size()) != n) {
      Fail(s.lines.size() > static_cast<size_t>(n) ? s.lines[n].number : s.lines.back().number,
           "the graph must have one row per variable (" + std::to_string(n) + ")",
           std::to_string(s.lines.size()) + " rows");
    }
    std::vector<std::vector<int>> parents(n);
    for (int i = 0; i < n; ++i) {
      const std::vector<std::string_view> t = Tokens(s.lines[i].text);
      if (static_cast<int>(t.size()) != n) {
        Fail(s.lines[i].number, "graph row must have " + std::to_string(n) + " entries",
             std::to_string(t.size()));
      }
      for (int j = 0; j < n; ++j) {
        if (Integer(s.lines[i], t[j], 0, 1) == 1) {
          if (i == j) Fail(s.lines[i].number, "a variable cannot be its own parent", t[j]);
          parents[j].push_back(i);
        }
      }
    }
    return parents;
  }

  // Kahn's algorithm; smallest index first, so the order is fixed by the file.
  std::vector<int> TopologicalOrder(const std::vector<std::vector<int>>& parents, const Section& g,
                                    const std::vector<std::string>& labels) const {
    const int n = static_cast<int>(parents.size());
    std::vector<int> missing(n);
    std::vector<std::vector<int>> children(n);
    for (int j = 0; j < n; ++j) {
      missing[j] = static_cast<int>(parents[j].size());
      for (int p : parents[j]) children[p].push_back(j);
    }
    std::set<int> ready;
    for (int j = 0; j < n; ++j) {
      if (missing[j] == 0) ready.insert(j);
    }
    std::vector<int> order;
    while (!ready.empty()) {
      const int v = *ready.begin();
      ready.erase(ready.begin());
      order.push_back(v);
      for (int c : children[v]) {
        if (--missing[c] == 0) ready.insert(c);
      }
    }
    if (static_cast<int>(order.size()) != n) {
      int on_cycle = 0;
      while (missing[on_cycle] == 0) ++on_cycle;
      Fail(g.header_line, "the graph has a cycle (it must be acyclic)", labels[on_cycle]);
    }
    return order;
  }

  std::vector<int> Sizes(const Section& s, int n) const {
    if (s.lines.size() != 1) Fail(s.lines[1].number, "sizes must be on one line", "");
    const std::vector<std::string_view> t = Tokens(s.lines[0].text);
    if (static_cast<int>(t.size()) != n) {
      Fail(s.lines[0].number, "need one size per variable (" + std::to_string(n) + ")",
           std::to_string(t.size()));
    }
    std::vector<int> r(n);
    for (int i = 0; i < n; ++i) r[i] = Integer(s.lines[0], t[i], 1, kMaxBins);
    return r;
  }

  // Counts of the variables first..n-1, their tables one after the other.
  void Counts(const Section& s, int first, BayesNet* net) const {
    const int n = net->size();
    double needed = 0;
    for (int i = first; i < n; ++i) {
      double q = 1;
      for (int p : net->parents[i]) q *= net->sizes[p];
      needed += q * net->sizes[i];
      if (needed > kMaxTableEntries) {
        Fail(s.header_line, "the tables would hold more than 5e7 counts", net->labels[i]);
      }
    }
    std::vector<double> values;
    values.reserve(static_cast<size_t>(needed));
    for (const Line& line : s.lines) {
      for (std::string_view tok : Tokens(line.text)) {
        if (values.size() >= static_cast<size_t>(needed)) {
          Fail(line.number,
               "more counts than the graph and sizes need (" +
                   std::to_string(static_cast<long>(needed)) + ")",
               tok);
        }
        const double v = Number(line, tok);
        if (v < 0) Fail(line.number, "counts must be >= 0", tok);
        values.push_back(v);
      }
    }
    if (values.size() != static_cast<size_t>(needed)) {
      Fail(s.lines.back().number,
           "fewer counts than the graph and sizes need (" +
               std::to_string(static_cast<long>(needed)) + ")",
           std::to_string(values.size()));
    }
    net->counts.assign(n, {});
    size_t at = 0;
    for (int i = first; i < n; ++i) {
      const size_t len = static_cast<size_t>(net->sizes[i]) * net->NumParentConfigs(i);
      net->counts[i].assign(values.begin() + at, values.begin() + at + len);
      at += len;
    }
  }

  BayesNet Net(const std::map<std::string, Section>& s, const std::string& suffix,
               int first_sampled, int line_for_error) const {
    BayesNet net;
    net.labels = Labels(Need(s, "labels_" + suffix, line_for_error));
    const int n = net.size();
    const Section& g = Need(s, "G_" + suffix, line_for_error);
    net.parents = Graph(g, n);
    net.order = TopologicalOrder(net.parents, g, net.labels);
    net.sizes = Sizes(Need(s, "r_" + suffix, line_for_error), n);
    Counts(Need(s, "N_" + suffix, line_for_error), first_sampled, &net);
    return net;
  }

 private:
  inline static const std::set<std::string> kKnown = {
      "labels_initial", "G_initial",    "r_initial",    "N_initial",  "labels_transition",
      "G_transition",   "r_transition", "N_transition", "boundaries", "resample_rates"};
  std::string where_;
};

}  // namespace

int BayesNet::NumParentConfigs(int var) const {
  int q = 1;
  for (int p : parents[var]) q *= sizes[p];
  return q;
}

int BayesNet::ParentConfig(int var, const std::vector<int>& bins) const {
  int j = 0, stride = 1;
  for (int p : parents[var]) {
    j += bins[p] * stride;
    stride *= sizes[p];
  }
  return j;
}

void BayesNet::Probabilities(int var, int column, double alpha, std::vector<double>* p) const {
  const int r = sizes[var];
  const double* n = counts[var].data() + static_cast<size_t>(r) * column;
  p->resize(r);
  double total = 0;
  for (int k = 0; k < r; ++k) total += n[k] + alpha;
  for (int k = 0; k < r; ++k) (*p)[k] = total > 0 ? (n[k] + alpha) / total : 1.0 / r;
}

int BayesNet::Find(std::string_view label) const {
  for (int i = 0; i < size(); ++i) {
    if (labels[i] == label) return i;
  }
  return -1;
}

double BayesNetModel::Dediscretize(int var, int bin, Rng& rng) const {
  const std::vector<double>& b = boundaries[var];
  if (b.empty()) return bin + 1;
  if (bin == zero_bins[var]) return 0;
  return rng.Uniform(b[bin], b[bin + 1]);
}

BayesNetModel ReadEncounterModel(std::string_view text, std::string_view where) {
  const Parser parser(where);
  const std::map<std::string, Section> s = parser.Split(text);
  // A missing section is reported at the file's last line (there is no line of its own).
  int last_line = 1;
  for (size_t i = 0; i < text.size(); ++i) last_line += text[i] == '\n';

  BayesNetModel m;
  m.initial = parser.Net(s, "initial", 0, last_line);
  const int n = m.initial.size();

  const char* transition_sections[] = {"labels_transition", "G_transition", "r_transition",
                                       "N_transition"};
  int present = 0;
  for (const char* name : transition_sections) present += s.contains(name);
  if (present != 0 && present != 4) {
    for (const char* name : transition_sections) {
      if (!s.contains(name)) {
        parser.Fail(last_line,
                    std::string("missing section '# ") + name +
                        "' (the transition sections come all together)",
                    "");
      }
    }
  }
  if (present == 4) {
    const int header = s.at("labels_transition").header_line;
    m.transition = parser.Net(s, "transition", n, last_line);
    const BayesNet& t = m.transition;
    if (t.size() <= n) {
      parser.Fail(header, "the transition network must add variables to the initial ones",
                  std::to_string(t.size()));
    }
    const Line& r_line = s.at("r_transition").lines[0];
    for (int i = 0; i < n; ++i) {
      if (t.sizes[i] != m.initial.sizes[i]) {
        parser.Fail(r_line.number, "the first sizes must equal r_initial's", t.labels[i]);
      }
    }
    // Each t+1 variable needs its time-t partner among the initial variables.
    for (int j = n; j < t.size(); ++j) {
      const std::string& label = t.labels[j];
      const size_t at = label.rfind("(t+1)");
      if (at == std::string::npos || at + 5 != label.size()) {
        parser.Fail(s.at("labels_transition").lines[0].number,
                    "a transition variable past the initial ones must end in '(t+1)'", label);
      }
      const std::string now = label.substr(0, at) + "(t)";
      const int i = t.Find(now);
      if (i < 0 || i >= n) {
        parser.Fail(s.at("labels_transition").lines[0].number,
                    "no '" + now + "' among the first (initial) variables for", label);
      }
      if (t.sizes[i] != t.sizes[j]) {
        parser.Fail(r_line.number, "x(t) and x(t+1) must have the same size", label);
      }
      m.temporal_map.emplace_back(i, j);
    }
  }

  const Section& b = parser.Need(s, "boundaries", last_line);
  if (static_cast<int>(b.lines.size()) != n) {
    parser.Fail(b.lines.size() > static_cast<size_t>(n) ? b.lines[n].number : b.lines.back().number,
                "need one boundaries line per initial variable (" + std::to_string(n) + ")",
                std::to_string(b.lines.size()) + " lines");
  }
  m.boundaries.resize(n);
  m.zero_bins.assign(n, -1);
  for (int i = 0; i < n; ++i) {
    const Line& line = b.lines[i];
    const std::vector<std::string_view> tok = Parser::Tokens(line.text);
    if (tok.size() == 1 && tok[0] == "*") continue;
    if (static_cast<int>(tok.size()) != m.initial.sizes[i] + 1) {
      parser.Fail(line.number,
                  "need '*' or " + std::to_string(m.initial.sizes[i] + 1) + " bin edges for " +
                      m.initial.labels[i],
                  std::to_string(tok.size()) + " values");
    }
    std::vector<double>& e = m.boundaries[i];
    for (std::string_view t : tok) {
      e.push_back(parser.Number(line, t));
      if (e.size() > 1 && !(e.back() > e[e.size() - 2])) {
        parser.Fail(line.number, "bin edges must increase", t);
      }
    }
    for (size_t k = 0; k + 1 < e.size(); ++k) {
      if (e[k] < 0 && e[k + 1] > 0) m.zero_bins[i] = static_cast<int>(k);
    }
  }

  const Section& rr = parser.Need(s, "resample_rates", last_line);
  if (rr.lines.size() != 1) parser.Fail(rr.lines[1].number, "rates must be on one line", "");
  const std::vector<std::string_view> tok = Parser::Tokens(rr.lines[0].text);
  if (static_cast<int>(tok.size()) != n) {
    parser.Fail(rr.lines[0].number,
                "need one rate per initial variable (" + std::to_string(n) + ")",
                std::to_string(tok.size()));
  }
  for (std::string_view t : tok) {
    const double v = parser.Number(rr.lines[0], t);
    if (v < 0 || v > 1) parser.Fail(rr.lines[0].number, "a rate must be in [0, 1]", t);
    m.resample_rates.push_back(v);
  }
  return m;
}

BayesNetModel ReadEncounterModelFile(const std::string& path) {
  return ReadEncounterModel(ReadFile(path), path);
}

std::string ShippedCorrelatedModelPath() {
  const char* env = std::getenv("DAASIM_ASSETS");
  const std::string root = env && *env ? env : DAASIM_DEFAULT_ASSET_DIR;
  return root + "/encounter_models/cor_v1.txt";
}

BayesNetModel ReadShippedCorrelatedModel() {
  return ReadEncounterModelFile(ShippedCorrelatedModelPath());
}

}  // namespace daasim::airspace
