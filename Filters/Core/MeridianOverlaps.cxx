#include "MeridianOverlaps.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <numeric>

namespace flowimaging
{
namespace
{
// Pieces below this share of their triangle's area are rounding slivers: dropped.
constexpr double kSliverShare = 0x1p-40;

// Whether (ax, ar) comes before (bx, br) lexicographically.
bool Before(double ax, double ar, double bx, double br)
{
  return ax < bx || (ax == bx && ar < br);
}

// Twice the signed area of (a, b, p), from the line through a and b taken in canonical
// order (lexicographically smaller end first) and the sign fixed afterwards, so that a
// line shared by two triangles classifies every point alike.
double SideOf(const double* a, const double* b, double px, double pr)
{
  const bool flip = !Before(a[0], a[1], b[0], b[1]);
  const double* p = flip ? b : a;
  const double* q = flip ? a : b;
  const double o = (q[0] - p[0]) * (pr - p[1]) - (q[1] - p[1]) * (px - p[0]);
  return flip ? -o : o;
}

// The part of `polygon` with sign * SideOf(a, b, .) >= 0 (Sutherland-Hodgman on one
// line). A crossing point is P + t (Q - P), t = dP / (dP - dQ): both signs compute it
// with the same bits, so the two parts of a cut share their new vertices exactly.
MeridianPolygon ClipByLine(const MeridianPolygon& polygon, const double* a, const double* b, double sign)
{
  MeridianPolygon out;
  const std::size_t n = polygon.size() / 2;
  if (n < 3)
    return out;
  out.reserve(polygon.size() + 4);
  std::vector<double> d(n);
  for (std::size_t i = 0; i < n; ++i)
    d[i] = SideOf(a, b, polygon[2 * i], polygon[2 * i + 1]);
  for (std::size_t i = 0; i < n; ++i)
  {
    const std::size_t j = (i + 1) % n;
    const double di = sign * d[i], dj = sign * d[j];
    if (di >= 0)
    {
      out.push_back(polygon[2 * i]);
      out.push_back(polygon[2 * i + 1]);
    }
    if ((di > 0 && dj < 0) || (di < 0 && dj > 0))
    {
      const double t = d[i] / (d[i] - d[j]);
      out.push_back(polygon[2 * i] + t * (polygon[2 * j] - polygon[2 * i]));
      out.push_back(polygon[2 * i + 1] + t * (polygon[2 * j + 1] - polygon[2 * i + 1]));
    }
  }
  if (out.size() < 6)
    out.clear();
  return out;
}

bool BoxesOverlap(double ax0, double ax1, double ar0, double ar1, double bx0, double bx1,
  double br0, double br1)
{
  return std::min(ax1, bx1) > std::max(ax0, bx0) && std::min(ar1, br1) > std::max(ar0, br0);
}
} // namespace

bool WinsOverlap(MeridianRule rule, std::int64_t keyA, double measureA, std::int64_t keyB,
  double measureB)
{
  if (keyA == keyB)
    return false;
  if (rule == MeridianRule::FinestCell && measureA != measureB)
    return measureA < measureB;
  return keyA < keyB;
}

std::vector<MeridianBox> BlockBoxes(
  const std::vector<RevolvedTriangle>& triangles, const std::vector<MeridianOwner>& owners)
{
  std::vector<MeridianBox> boxes;
  for (std::size_t t = 0; t < triangles.size(); ++t)
  {
    const RevolvedTriangle& tri = triangles[t];
    const std::int64_t key = owners[t].Key;
    auto it = std::lower_bound(boxes.begin(), boxes.end(), key,
      [](const MeridianBox& b, std::int64_t k) { return b.Key < k; });
    if (it == boxes.end() || it->Key != key)
    {
      MeridianBox box;
      box.Key = key;
      box.XMin = tri.XMin;
      box.XMax = tri.XMax;
      box.RMin = tri.RMin;
      box.RMax = tri.RMax;
      boxes.insert(it, box);
      continue;
    }
    it->XMin = std::min(it->XMin, tri.XMin);
    it->XMax = std::max(it->XMax, tri.XMax);
    it->RMin = std::min(it->RMin, tri.RMin);
    it->RMax = std::max(it->RMax, tri.RMax);
  }
  return boxes;
}

std::vector<std::int64_t> OverlapCandidates(const std::vector<RevolvedTriangle>& triangles,
  const std::vector<MeridianOwner>& owners, const std::vector<MeridianBox>& boxes)
{
  std::vector<std::int64_t> candidates;
  // The boxes of other keys that meet this rank's block of a key (most keys meet none).
  const std::vector<MeridianBox> own = BlockBoxes(triangles, owners);
  std::vector<std::vector<const MeridianBox*>> others(own.size());
  for (std::size_t k = 0; k < own.size(); ++k)
    for (const MeridianBox& b : boxes)
      if (b.Key != own[k].Key &&
        BoxesOverlap(own[k].XMin, own[k].XMax, own[k].RMin, own[k].RMax, b.XMin, b.XMax, b.RMin,
          b.RMax))
        others[k].push_back(&b);
  for (std::size_t t = 0; t < triangles.size(); ++t)
  {
    const std::size_t k = std::size_t(std::lower_bound(own.begin(), own.end(), owners[t].Key,
                                        [](const MeridianBox& b, std::int64_t key) { return b.Key < key; }) -
      own.begin());
    const RevolvedTriangle& tri = triangles[t];
    for (const MeridianBox* b : others[k])
      if (BoxesOverlap(tri.XMin, tri.XMax, tri.RMin, tri.RMax, b->XMin, b->XMax, b->RMin, b->RMax))
      {
        candidates.push_back(std::int64_t(t));
        break;
      }
  }
  return candidates;
}

void AppendCandidateRecords(const std::vector<RevolvedTriangle>& triangles,
  const std::vector<MeridianOwner>& owners, const std::vector<std::int64_t>& candidates,
  std::vector<double>& records)
{
  records.reserve(records.size() + kCandidateRecord * candidates.size());
  for (const std::int64_t c : candidates)
  {
    const RevolvedTriangle& tri = triangles[std::size_t(c)];
    for (int i = 0; i < 3; ++i)
    {
      records.push_back(tri.X[i]);
      records.push_back(tri.R[i]);
    }
    // Keys are flat indices, far below 2^53: exact as doubles.
    records.push_back(double(owners[std::size_t(c)].Key));
    records.push_back(owners[std::size_t(c)].Measure);
  }
}

double PolygonArea2(const MeridianPolygon& polygon)
{
  const std::size_t n = polygon.size() / 2;
  double sum = 0.0;
  for (std::size_t i = 1; i + 1 < n; ++i)
    sum += (polygon[2 * i] - polygon[0]) * (polygon[2 * i + 3] - polygon[1]) -
      (polygon[2 * i + 1] - polygon[1]) * (polygon[2 * i + 2] - polygon[0]);
  return sum;
}

bool SubtractTriangle(const MeridianPolygon& polygon, const double w[6], double minArea2,
  std::vector<MeridianPolygon>& out)
{
  // The triangle counter-clockwise: its inside lies left of every edge.
  std::array<const double*, 3> v = { w, w + 2, w + 4 };
  const double area2 = (w[2] - w[0]) * (w[5] - w[1]) - (w[3] - w[1]) * (w[4] - w[0]);
  if (!(std::fabs(area2) > 0))
    return false;
  if (area2 < 0)
    std::swap(v[1], v[2]);
  // Does it overlap the polygon by more than a sliver?
  MeridianPolygon inside = polygon;
  for (int e = 0; e < 3 && !inside.empty(); ++e)
    inside = ClipByLine(inside, v[e], v[(e + 1) % 3], 1.0);
  if (!(PolygonArea2(inside) > minArea2))
    return false;
  // The parts beyond each edge line in turn; what is left inside all three is covered.
  MeridianPolygon rest = polygon;
  for (int e = 0; e < 3 && !rest.empty(); ++e)
  {
    MeridianPolygon beyond = ClipByLine(rest, v[e], v[(e + 1) % 3], -1.0);
    if (PolygonArea2(beyond) > minArea2)
      out.push_back(std::move(beyond));
    rest = ClipByLine(rest, v[e], v[(e + 1) % 3], 1.0);
  }
  return true;
}

MeridianOverlapStats ResolveMeridianOverlaps(MeridianRule rule, const std::vector<double>& records,
  const std::vector<std::int64_t>& candidates, std::vector<RevolvedTriangle>& triangles,
  std::vector<MeridianOwner>& owners, std::vector<RevolvedGradient>* gradients)
{
  MeridianOverlapStats stats;
  const std::size_t m = records.size() / kCandidateRecord;
  if (m == 0 || candidates.empty())
    return stats;
  // The records' boxes, binned on a grid of about m bins over their union.
  std::vector<std::array<double, 4>> box(m);
  double x0 = HUGE_VAL, x1 = -HUGE_VAL, r0 = HUGE_VAL, r1 = -HUGE_VAL;
  for (std::size_t k = 0; k < m; ++k)
  {
    const double* p = &records[kCandidateRecord * k];
    box[k] = { std::min({ p[0], p[2], p[4] }), std::max({ p[0], p[2], p[4] }),
      std::min({ p[1], p[3], p[5] }), std::max({ p[1], p[3], p[5] }) };
    x0 = std::min(x0, box[k][0]);
    x1 = std::max(x1, box[k][1]);
    r0 = std::min(r0, box[k][2]);
    r1 = std::max(r1, box[k][3]);
  }
  const int nb = std::max(1, std::min(4096, int(std::ceil(std::sqrt(double(m))))));
  const double bx = (x1 - x0) / nb, br = (r1 - r0) / nb;
  auto binRange = [&](double lo, double hi, double origin, double width, int& b0, int& b1) {
    b0 = width > 0 ? int(std::floor((lo - origin) / width)) : 0;
    b1 = width > 0 ? int(std::floor((hi - origin) / width)) : 0;
    b0 = std::max(0, std::min(nb - 1, b0));
    b1 = std::max(0, std::min(nb - 1, b1));
  };
  std::vector<std::int64_t> start(std::size_t(nb) * nb + 1, 0);
  std::vector<std::int64_t> members;
  for (int pass = 0; pass < 2; ++pass)
  {
    std::vector<std::int64_t> fill(start.begin(), start.end() - 1);
    for (std::size_t k = 0; k < m; ++k)
    {
      int i0, i1, j0, j1;
      binRange(box[k][0], box[k][1], x0, bx, i0, i1);
      binRange(box[k][2], box[k][3], r0, br, j0, j1);
      for (int j = j0; j <= j1; ++j)
        for (int i = i0; i <= i1; ++i)
        {
          const std::size_t b = std::size_t(j) * nb + i;
          if (pass == 0)
            ++start[b + 1];
          else
            members[std::size_t(fill[b]++)] = std::int64_t(k);
        }
    }
    if (pass == 0)
    {
      std::partial_sum(start.begin(), start.end(), start.begin());
      members.assign(std::size_t(start.back()), 0);
    }
  }

  std::vector<unsigned char> isCandidate(triangles.size(), 0);
  for (const std::int64_t c : candidates)
    isCandidate[std::size_t(c)] = 1;
  std::vector<std::int64_t> stamp(m, -1);
  std::vector<std::size_t> winners;
  std::vector<RevolvedTriangle> outTriangles;
  std::vector<MeridianOwner> outOwners;
  std::vector<RevolvedGradient> outGradients;
  outTriangles.reserve(triangles.size());
  outOwners.reserve(triangles.size());
  if (gradients)
    outGradients.reserve(triangles.size());
  std::vector<MeridianPolygon> pieces, next;
  for (std::size_t t = 0; t < triangles.size(); ++t)
  {
    const RevolvedTriangle& tri = triangles[t];
    const MeridianOwner own = owners[t];
    auto keep = [&]() {
      outTriangles.push_back(tri);
      outOwners.push_back(own);
      if (gradients)
        outGradients.push_back((*gradients)[t]);
    };
    if (!isCandidate[t])
    {
      keep();
      continue;
    }
    // The winning records of other blocks whose boxes overlap the triangle's.
    winners.clear();
    int i0, i1, j0, j1;
    binRange(tri.XMin, tri.XMax, x0, bx, i0, i1);
    binRange(tri.RMin, tri.RMax, r0, br, j0, j1);
    for (int j = j0; j <= j1; ++j)
      for (int i = i0; i <= i1; ++i)
      {
        const std::size_t b = std::size_t(j) * nb + i;
        for (std::int64_t s = start[b]; s < start[b + 1]; ++s)
        {
          const std::size_t k = std::size_t(members[std::size_t(s)]);
          if (stamp[k] == std::int64_t(t))
            continue;
          stamp[k] = std::int64_t(t);
          const double* p = &records[kCandidateRecord * k];
          if (WinsOverlap(rule, std::int64_t(p[6]), p[7], own.Key, own.Measure) &&
            BoxesOverlap(tri.XMin, tri.XMax, tri.RMin, tri.RMax, box[k][0], box[k][1], box[k][2],
              box[k][3]))
            winners.push_back(k);
        }
      }
    if (winners.empty())
    {
      keep();
      continue;
    }
    // A canonical order: key, then coordinates (the same on any number of ranks).
    std::sort(winners.begin(), winners.end(), [&](std::size_t a, std::size_t b) {
      const double* p = &records[kCandidateRecord * a];
      const double* q = &records[kCandidateRecord * b];
      if (p[6] != q[6])
        return p[6] < q[6];
      return std::lexicographical_compare(p, p + 6, q, q + 6);
    });
    // The triangle counter-clockwise, less every winner.
    MeridianPolygon start0 = { tri.X[0], tri.R[0], tri.X[1], tri.R[1], tri.X[2], tri.R[2] };
    const double area2 = PolygonArea2(start0);
    if (area2 < 0)
      start0 = { tri.X[0], tri.R[0], tri.X[2], tri.R[2], tri.X[1], tri.R[1] };
    const double minArea2 = kSliverShare * std::fabs(area2);
    pieces.assign(1, start0);
    bool changed = false;
    for (const std::size_t k : winners)
    {
      next.clear();
      for (const MeridianPolygon& piece : pieces)
        if (SubtractTriangle(piece, &records[kCandidateRecord * k], minArea2, next))
          changed = true;
        else
          next.push_back(piece);
      pieces.swap(next);
      if (pieces.empty())
        break;
    }
    if (!changed)
    {
      keep();
      continue;
    }
    ++stats.Clipped;
    std::int64_t made = 0;
    // Every piece fanned into triangles with the triangle's own linear field.
    for (const MeridianPolygon& piece : pieces)
      for (std::size_t v = 1; v + 1 < piece.size() / 2; ++v)
      {
        const double X[3] = { piece[0], piece[2 * v], piece[2 * v + 2] };
        const double R[3] = { piece[1], piece[2 * v + 1], piece[2 * v + 3] };
        const double f0[3] = { tri.F0 + tri.Fx * (X[0] - tri.X[0]) + tri.Fr * (R[0] - tri.R[0]),
          0.0, 0.0 };
        RevolvedTriangle part;
        if (!SetRevolvedTriangle(part, X, R, f0, true))
          continue;
        part.Fx = tri.Fx;
        part.Fr = tri.Fr;
        outTriangles.push_back(part);
        outOwners.push_back(own);
        if (gradients)
          outGradients.push_back((*gradients)[t]); // a field of the plane: the same
        ++made;
      }
    stats.Pieces += made;
    stats.Removed += made == 0 ? 1 : 0;
  }
  triangles.swap(outTriangles);
  owners.swap(outOwners);
  if (gradients)
    gradients->swap(outGradients);
  return stats;
}

} // namespace flowimaging
