#include "frontend/analysis/cell_summary.hpp"

#include "frontend/analysis/csv_table.hpp"

#include <algorithm>
#include <map>
#include <stdexcept>

namespace gisim {

std::vector<CellSummary> summarise_cells(const std::vector<FrameRecord>& frames) {
  std::vector<int> order;
  std::map<int, std::vector<const FrameRecord*>> by_cell;
  for (const auto& f : frames) {
    if (!by_cell.count(f.cell)) order.push_back(f.cell);
    by_cell[f.cell].push_back(&f);
  }
  std::vector<CellSummary> out;
  for (int cell : order) {
    const auto& fs = by_cell[cell];
    CellSummary s;
    s.machines = fs.front()->machines;
    s.photons = fs.front()->photons;
    s.clock = fs.front()->clock;
    s.frames = int(fs.size());
    std::vector<double> ms;
    for (const auto* f : fs) {
      ms.push_back(f->frame_s * 1e3);
      s.clock_total_s += f->frame_s;
      s.wall_total_s += f->wall_s;
      // Worst-case traffic is the same every frame; report the largest if a mode ever varies.
      s.rounds = std::max(s.rounds, f->rounds);
      s.master_messages_per_frame =
          std::max<std::uint64_t>(s.master_messages_per_frame, f->master_messages_sent + f->master_messages_received);
      s.master_bytes_per_frame =
          std::max<std::uint64_t>(s.master_bytes_per_frame, f->master_bytes_sent + f->master_bytes_received);
      s.elements_per_frame = std::max<std::uint64_t>(s.elements_per_frame, f->elements_moved());
    }
    std::sort(ms.begin(), ms.end());
    s.min_ms = ms.front();
    s.max_ms = ms.back();
    const std::size_t n = ms.size();
    s.median_ms = n % 2 ? ms[n / 2] : 0.5 * (ms[n / 2 - 1] + ms[n / 2]);
    s.mean_ms = s.clock_total_s * 1e3 / double(n);
    s.fps = 1e3 / s.mean_ms;
    out.push_back(s);
  }
  return out;
}

std::string cells_csv(const std::vector<CellSummary>& cells) {
  std::vector<std::string> columns{"machines",
                                   "photons",
                                   "frames",
                                   "clock",
                                   "mean_frame_ms",
                                   "fps",
                                   "min_frame_ms",
                                   "median_frame_ms",
                                   "max_frame_ms",
                                   "rounds",
                                   "master_messages_per_frame",
                                   "master_bytes_per_frame",
                                   "elements_per_frame",
                                   "clock_total_s"};
  const std::vector<std::string> accuracy_columns{
      "reference", "density_rule", "k", "accuracy_points", "rms_rel_error", "bias", "mean_knn_radius"};
  const bool accuracy = !cells.empty() && cells.front().accuracy;
  if (accuracy) columns.insert(columns.end(), accuracy_columns.begin(), accuracy_columns.end());
  CsvTable t(columns);
  for (const auto& c : cells) {
    t.add(c.machines).add(c.photons).add(c.frames).add(c.clock).add(c.mean_ms).add(c.fps);
    t.add(c.min_ms).add(c.median_ms).add(c.max_ms).add(c.rounds).add(c.master_messages_per_frame);
    t.add(c.master_bytes_per_frame).add(c.elements_per_frame).add(c.clock_total_s);
    if (accuracy) {
      if (!c.accuracy) {  // not measured for this cell: no figures
        for (std::size_t i = 0; i < accuracy_columns.size(); ++i) t.add_empty();
        t.end_row();
        continue;
      }
      const auto& a = *c.accuracy;
      t.add(a.reference).add(a.density_rule).add(a.k).add(a.points);
      // No reference points: no error, left empty.
      if (a.points > 0) t.add(a.rms_rel_error);
      else t.add_empty();
      if (a.points > 0 && a.bias_known) t.add(a.bias);
      else t.add_empty();
      t.add(a.mean_radius);
    }
    t.end_row();
  }
  return t.str();
}

std::string physical_cells_csv(const std::vector<FrameRecord>& frames) {
  std::vector<int> order;
  std::map<int, std::vector<const FrameRecord*>> by_cell;
  for (const auto& f : frames) {
    if (!by_cell.count(f.cell)) order.push_back(f.cell);
    by_cell[f.cell].push_back(&f);
  }
  CsvTable t({"machines",
              "photons",
              "frames",
              "clock",
              "emitted",
              "escaped",
              "absorbed",
              "cut_at_limit",
              "numerical",
              "hits_stored",
              "rounds",
              "photons_left_partitions",
              "master_memory_bytes",
              "max_slave_memory_bytes",
              "master_compute_s",
              "master_send_s",
              "master_receive_s",
              "master_idle_s",
              "slave_compute_s",
              "slave_send_s",
              "slave_receive_s",
              "slave_idle_s"});
  for (int cell : order) {
    const auto& fs = by_cell[cell];
    const double n = double(fs.size());
    double e = 0, esc = 0, ab = 0, cut = 0, num = 0, hits = 0, rounds = 0, left = 0;
    std::uint64_t master_mem = 0, slave_mem = 0;  // the largest over the frames: a byte count, exact
    RankTime master, slave;
    for (const auto* f : fs) {
      e += double(f->budget.emitted);
      esc += double(f->budget.escaped);
      ab += double(f->budget.absorbed);
      cut += double(f->budget.cut_at_limit);
      num += double(f->budget.numerical);
      hits += double(f->budget.hits_stored);
      rounds += f->rounds;
      for (auto v : f->photons_left_partition) left += double(v);
      if (!f->rank_memory_bytes.empty()) master_mem = std::max<std::uint64_t>(master_mem, f->rank_memory_bytes[0]);
      for (std::size_t r = 1; r < f->rank_memory_bytes.size(); ++r)
        slave_mem = std::max<std::uint64_t>(slave_mem, f->rank_memory_bytes[r]);
      if (f->rank_times.empty()) continue;
      const auto& m = f->rank_times[0];
      master.compute_s += m.compute_s / n;
      master.send_s += m.send_s / n;
      master.receive_s += m.receive_s / n;
      master.idle_s += m.idle_s / n;
      const double slaves = double(f->rank_times.size() - 1);
      for (std::size_t r = 1; r < f->rank_times.size(); ++r) {  // mean over slaves and frames
        slave.compute_s += f->rank_times[r].compute_s / (n * slaves);
        slave.send_s += f->rank_times[r].send_s / (n * slaves);
        slave.receive_s += f->rank_times[r].receive_s / (n * slaves);
        slave.idle_s += f->rank_times[r].idle_s / (n * slaves);
      }
    }
    const auto* f0 = fs.front();
    t.add(f0->machines).add(f0->photons).add(fs.size()).add(f0->clock);
    t.add(e / n).add(esc / n).add(ab / n).add(cut / n).add(num / n).add(hits / n).add(rounds / n).add(left / n);
    t.add(master_mem).add(slave_mem);
    t.add(master.compute_s).add(master.send_s).add(master.receive_s).add(master.idle_s);
    t.add(slave.compute_s).add(slave.send_s).add(slave.receive_s).add(slave.idle_s);
    t.end_row();
  }
  return t.str();
}

std::string cells_wall_csv(const std::vector<CellSummary>& cells) {
  CsvTable t({"machines", "photons", "frames", "wall_total_s", "wall_s_per_frame"});
  for (const auto& c : cells)
    t.add(c.machines).add(c.photons).add(c.frames).add(c.wall_total_s).add(c.wall_total_s / c.frames).end_row();
  return t.str();
}

}  // namespace gisim
