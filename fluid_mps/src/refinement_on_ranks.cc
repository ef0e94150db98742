// The refinement stage (particle_refinement.hpp) on several ranks (domain.hpp).
//
// Splits are a particle's own affair: each rank splits its owned particles, and the children's
// ids are numbered rank after rank, so that ids stay unique and compact (the probes index by
// id). A merge takes a group of fine particles that a slab's cut may have shared between ranks:
// copies of every rank's merge candidates go to the first rank, which forms the groups as a run
// alone would. Only where something split or merged do the rows change: the merged groups'
// particles leave their ranks, the merged ones join the first rank, and the rows are
// distributed again (a new halo, the lists rebuilt). A stage whose candidates find no group,
// as when fine particles wait beyond a zone for the rest of their family, leaves the halo and
// the lists as they are.
#include <algorithm>
#include <unordered_map>

#include "mps/solver.hpp"

namespace mps {

RefinementCounts Solver::refinement_stage_on_ranks() {
  const std::size_t own = owned_rows();
  if (!domain_->any(refinement_->has_work(p_, own))) return {};
  const std::size_t rows = p_.size();  // owned, then halo; the children go after
  // Splits of owned rows.
  const std::int64_t first_new = next_id_;  // the same on every rank
  RefinementCounts c = refinement_->apply(p_, gravity_now(), next_id_, true, false, own);
  long long total = 0;
  const long long before = domain_->exclusive_prefix(next_id_ - first_new, total);
  for (std::size_t i = rows; i < p_.size(); ++i) p_.id[i] += before;
  // Splits keep the parent's row as its first child (and id); the others are new ids.
  for (std::size_t i = 0; i < own; ++i)
    if (p_.id[i] >= first_new) p_.id[i] += before;
  next_id_ = first_new + total;
  // Merges: every rank's candidates, copied to the first rank.
  std::vector<std::uint8_t> flag(own);
  for (std::size_t i = 0; i < own; ++i) flag[i] = refinement_->merge_candidate(p_, i);
  Particles cand = domain_->copy_to_first(p_, flag);
  std::vector<std::int64_t> gone;  // ids of every particle of a merged group
  Particles merged;                // the particles the merges made (first rank)
  if (domain_->first() && cand.size() > 0) {
    std::unordered_map<std::int64_t, std::int32_t> level_of;
    for (std::size_t k = 0; k < cand.size(); ++k) level_of[cand.id[k]] = cand.level[k];
    std::int64_t unused = next_id_;
    const RefinementCounts m = refinement_->apply(cand, gravity_now(), unused, false, true);
    c += m;
    if (m.merges > 0) {
      // A survivor whose level changed is a merged particle (it carries its group's least id);
      // every candidate but the unchanged survivors leaves its rank.
      std::unordered_map<std::int64_t, bool> unchanged;
      std::vector<std::int32_t> made;
      for (std::size_t k = 0; k < cand.size(); ++k) {
        if (cand.level[k] == level_of.at(cand.id[k]))
          unchanged[cand.id[k]] = true;
        else
          made.push_back(static_cast<std::int32_t>(k));
      }
      for (const auto& [id, lev] : level_of)
        if (!unchanged.count(id)) gone.push_back(id);
      std::sort(gone.begin(), gone.end());
      cand.permute(made);
      merged = std::move(cand);
    }
  }
  gone = domain_->share_ids(std::move(gone));
  if (!domain_->any(c.splits > 0 || !gone.empty())) return c;  // c: zero here
  // The rows change: owned rows but the merged groups', the children, the merged particles.
  std::vector<std::int32_t> keep;
  keep.reserve(p_.size());
  for (std::size_t i = 0; i < own; ++i)
    if (!std::binary_search(gone.begin(), gone.end(), p_.id[i]))
      keep.push_back(static_cast<std::int32_t>(i));
  for (std::size_t i = rows; i < p_.size(); ++i) keep.push_back(static_cast<std::int32_t>(i));
  p_.permute(keep);
  for (std::size_t k = 0; k < merged.size(); ++k) {
    p_.add(merged.x[k], merged.y[k], merged.z[k], merged.l[k]);
    const std::size_t i = p_.size() - 1;
    p_.vx[i] = merged.vx[k], p_.vy[i] = merged.vy[k], p_.vz[i] = merged.vz[k];
    p_.p[i] = merged.p[k], p_.n[i] = merged.n[k], p_.rho[i] = merged.rho[k];
    p_.level[i] = merged.level[k], p_.home[i] = merged.home[k];
    p_.surface[i] = merged.surface[k], p_.id[i] = merged.id[k];
  }
  domain_->redistribute(*this);  // every row is this rank's now
  if (c.splits == 0 && c.merges == 0) return c;
  refined_ += c;
  n_wall_.resize(p_.size(), 0.0);
  lists_valid_ = false;
  return c;
}

}  // namespace mps
