// Degenerate and random cells (property-based): random, nearly flat and needle tetrahedra
// and jittered or nearly flat hexahedra give finite, non-negative chords that match
// clipping, within bounds derived from the rounding of their inputs.
#include "ExtremeCaseSupport.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <random>
#include <string>
#include <vector>

using namespace flowimaging_test;

// ---- 4 and 6. Degenerate and random cells and meshes (property-based) ----------------
//
// Rounding model for single cells: coordinates of size `extent` are known to eps x extent;
// a crossing depth on a face seen at |n_z| (unit normal) has slope sqrt(1 - n_z^2) / |n_z|,
// so a backward-stable chord is exact to ~eps x extent x (1 + 1 / |n_z|) for any cell,
// however thin. The checks below allow 8 times that.

namespace
{
struct P3
{
  double x[3];
};

double Norm(const double* a)
{
  return std::sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]);
}

// Smallest |n_z| of the unit normals of the four faces of a tet.
double MinFaceNz(const P3 p[4])
{
  double nz = 1.0;
  for (int k = 0; k < 4; ++k)
  {
    const double* a = p[(k + 1) % 4].x;
    const double* b = p[(k + 2) % 4].x;
    const double* c = p[(k + 3) % 4].x;
    const double u[3] = { b[0] - a[0], b[1] - a[1], b[2] - a[2] };
    const double v[3] = { c[0] - a[0], c[1] - a[1], c[2] - a[2] };
    const double n[3] = { u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2],
      u[0] * v[1] - u[1] * v[0] };
    const double len = Norm(n);
    nz = std::min(nz, len > 0 ? std::fabs(n[2]) / len : 0.0);
  }
  return nz;
}

double Extent(const P3* p, int n, double* diameter)
{
  double extent = 0.0, diam = 0.0;
  for (int a = 0; a < n; ++a)
  {
    for (int c = 0; c < 3; ++c)
      extent = std::max(extent, std::fabs(p[a].x[c]));
    for (int b = a + 1; b < n; ++b)
    {
      const double e[3] = { p[a].x[0] - p[b].x[0], p[a].x[1] - p[b].x[1], p[a].x[2] - p[b].x[2] };
      diam = std::max(diam, Norm(e));
    }
  }
  if (diameter)
    *diameter = diam;
  return extent;
}

// Chord of one tet along (s, t), with value 1 (integral returned too).
double TetSample(const P3 p[4], double s, double t, double* integral)
{
  static const double one = 1.0;
  const double* pp[4] = { p[0].x, p[1].x, p[2].x, p[3].x };
  const double* ff[4] = { &one, &one, &one, &one };
  TetChord tet;
  tet.Setup(pp, ff, 1);
  return tet.Integrate(s, t, 1.0, integral);
}

// Rays for a cell: random positions in its projected box (widened by 10%), its projected
// vertices and edge midpoints (the tie cases).
std::vector<std::pair<double, double>> CellRays(const P3* p, int n, std::mt19937& rng, int random)
{
  double lo[2] = { 1e300, 1e300 }, hi[2] = { -1e300, -1e300 };
  for (int k = 0; k < n; ++k)
    for (int c = 0; c < 2; ++c)
    {
      lo[c] = std::min(lo[c], p[k].x[c]);
      hi[c] = std::max(hi[c], p[k].x[c]);
    }
  std::vector<std::pair<double, double>> rays;
  std::uniform_real_distribution<double> uni(-0.05, 1.05);
  for (int r = 0; r < random; ++r)
    rays.emplace_back(lo[0] + (hi[0] - lo[0]) * uni(rng), lo[1] + (hi[1] - lo[1]) * uni(rng));
  for (int a = 0; a < n; ++a)
  {
    rays.emplace_back(p[a].x[0], p[a].x[1]);
    for (int b = a + 1; b < n; ++b)
      rays.emplace_back(0.5 * (p[a].x[0] + p[b].x[0]), 0.5 * (p[a].x[1] + p[b].x[1]));
  }
  return rays;
}

// Signed chords (sum of weight x tet chord) and the tets' own chords of one hexahedron.
struct HexSampler
{
  CellTets Cell;
  TetChord Tets[flowimaging::kMaxTetsPerCell];
  bool Ok = false;
  explicit HexSampler(const P3 p[8])
  {
    static const double one = 1.0;
    const double* pts[8];
    const double* vals[8];
    for (int k = 0; k < 8; ++k)
    {
      pts[k] = p[k].x;
      vals[k] = &one;
    }
    this->Ok = DecomposeCell(CellKind::Hexahedron, pts, vals, 1, this->Cell);
    for (int t = 0; this->Ok && t < this->Cell.NumberOfTets; ++t)
    {
      const int* v = this->Cell.Tets[t];
      const double* tp[4] = { this->Cell.Points[v[0]], this->Cell.Points[v[1]],
        this->Cell.Points[v[2]], this->Cell.Points[v[3]] };
      const double* tf[4] = { this->Cell.Values[v[0]], this->Cell.Values[v[1]],
        this->Cell.Values[v[2]], this->Cell.Values[v[3]] };
      this->Tets[t].Setup(tp, tf, 1);
    }
  }
  // Returns the signed chord; minTet receives the smallest tet chord, integral the
  // weighted integral of the constant 1.
  double Integrate(double s, double t, double& minTet, double& integral) const
  {
    double chord = 0.0, in[1] = { 0.0 };
    minTet = 0.0;
    for (int k = 0; k < this->Cell.NumberOfTets; ++k)
    {
      const double c = this->Tets[k].Integrate(s, t, this->Cell.Weights[k], in);
      minTet = std::min(minTet, c);
      chord += this->Cell.Weights[k] * c;
    }
    integral = in[0];
    return chord;
  }
};

const double kCube[8][3] = { { 0, 0, 0 }, { 1, 0, 0 }, { 1, 1, 0 }, { 0, 1, 0 }, { 0, 0, 1 },
  { 1, 0, 1 }, { 1, 1, 1 }, { 0, 1, 1 } };

// A random affine map x -> A x, A = 1.5 I + entries uniform in [-1, 1) (well conditioned).
struct RandomAffine
{
  double A[3][3];
  RandomAffine(std::mt19937& rng, std::uniform_real_distribution<double>& uni)
  {
    for (auto& row : this->A)
      for (double& a : row)
        a = uni(rng);
    for (int i = 0; i < 3; ++i)
      this->A[i][i] += 1.5;
  }
  void Apply(const double q[3], P3& p) const
  {
    for (int i = 0; i < 3; ++i)
      p.x[i] = this->A[i][0] * q[0] + this->A[i][1] * q[1] + this->A[i][2] * q[2];
  }
};

// The checks every hexahedron's rays get: a finite chord and integral, no signed chord
// below -2 roundoff, no tet's own chord below -roundoff.
struct HexRayChecks
{
  Violations Finite, Negative, NegativeTet;
  long Rays = 0;
  // The signed chord of the ray through `hex`; `integral` receives its integral of 1.
  double Check(const HexSampler& hex, const std::pair<double, double>& ray, double roundoff,
    const std::string& what, double& integral)
  {
    double minTet;
    const double chord = hex.Integrate(ray.first, ray.second, minTet, integral);
    ++this->Rays;
    this->Finite.Add(std::isfinite(chord) && std::isfinite(integral) ? 0.0 : 1.0, 0.0, what);
    this->Negative.Add(std::min(chord, 0.0), 2 * roundoff, what);
    this->NegativeTet.Add(minTet, roundoff, what);
    return chord;
  }
};
} // namespace

TEST(DegenerateCells, RandomTetsMatchClippingAndAreNonNegative)
{
  // 4000 random tets, vertices uniform in [-1, 1]^3, 22 rays each (12 random, 4 through
  // the vertices, 6 through the edge midpoints): chords finite, >= -roundoff, <= the
  // diameter, the integral of 1 equal to the chord; well-shaped tets (6|V| >= 0.05 d^3)
  // agree with clipping the ray by the four half-spaces to 1e-12 d.
  std::mt19937 rng(6000);
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  Violations finite, negative, longer, integral, clip;
  long rays = 0, compared = 0;
  double worstClip = 0.0;
  for (int n = 0; n < 4000; ++n)
  {
    P3 p[4];
    for (auto& v : p)
      for (double& c : v.x)
        c = uni(rng);
    double diameter;
    const double extent = Extent(p, 4, &diameter);
    const double roundoff = 8 * kEps * extent * (1.0 + 1.0 / std::max(MinFaceNz(p), 1e-6));
    const double six = SixVolume(p[0].x, p[1].x, p[2].x, p[3].x);
    const bool wellShaped = std::fabs(six) >= 0.05 * diameter * diameter * diameter;
    double planeN[4][3], planeC[4];
    for (int k = 0; k < 4; ++k)
    {
      const double* a = p[(k + 1) % 4].x;
      const double* b = p[(k + 2) % 4].x;
      const double* c = p[(k + 3) % 4].x;
      const double u[3] = { b[0] - a[0], b[1] - a[1], b[2] - a[2] };
      const double v[3] = { c[0] - a[0], c[1] - a[1], c[2] - a[2] };
      double* nrm = planeN[k];
      nrm[0] = u[1] * v[2] - u[2] * v[1];
      nrm[1] = u[2] * v[0] - u[0] * v[2];
      nrm[2] = u[0] * v[1] - u[1] * v[0];
      planeC[k] = nrm[0] * a[0] + nrm[1] * a[1] + nrm[2] * a[2];
      const double* o = p[k].x;
      if (nrm[0] * o[0] + nrm[1] * o[1] + nrm[2] * o[2] > planeC[k])
      {
        for (int i = 0; i < 3; ++i)
          nrm[i] = -nrm[i];
        planeC[k] = -planeC[k];
      }
    }
    for (const auto& ray : CellRays(p, 4, rng, 12))
    {
      double in[1] = { 0.0 };
      const double chord = TetSample(p, ray.first, ray.second, in);
      const std::string what = "tet " + std::to_string(n);
      ++rays;
      finite.Add(std::isfinite(chord) && std::isfinite(in[0]) ? 0.0 : 1.0, 0.0, what);
      negative.Add(std::min(chord, 0.0), roundoff, what);
      longer.Add(std::max(chord - diameter, 0.0), roundoff, what);
      integral.Add(in[0] - chord, 4 * kEps * extent, what);
      if (wellShaped)
      {
        double z0 = -1e300, z1 = 1e300;
        bool empty = false;
        for (int k = 0; k < 4 && !empty; ++k)
        {
          const double no = planeN[k][0] * ray.first + planeN[k][1] * ray.second;
          const double nd = planeN[k][2];
          if (nd > 0)
            z1 = std::min(z1, (planeC[k] - no) / nd);
          else if (nd < 0)
            z0 = std::max(z0, (planeC[k] - no) / nd);
          else if (no > planeC[k])
            empty = true;
        }
        const double expected = (!empty && z1 > z0) ? z1 - z0 : 0.0;
        clip.Add(chord - expected, 1e-12 * diameter, what);
        worstClip = std::max(worstClip, std::fabs(chord - expected) / diameter);
        ++compared;
      }
    }
  }
  EXPECT_GT(compared, 10000);
  EXPECT_EQ(finite.Count, 0) << finite.Example;
  EXPECT_EQ(negative.Count, 0) << "worst " << negative.Worst << " x roundoff, " << negative.Example;
  EXPECT_EQ(longer.Count, 0) << longer.Example;
  EXPECT_EQ(integral.Count, 0) << integral.Example;
  EXPECT_EQ(clip.Count, 0) << clip.Example;
  std::cout << "[ measured ] " << rays << " rays through random tets, " << compared
            << " against clipping: max |chord - clip| / diameter " << worstClip << std::endl;
}

TEST(DegenerateCells, NearlyFlatTetsHaveTinyNonNegativeChords)
{
  // 4000 nearly degenerate tets: three random vertices, the fourth an affine combination
  // of them (inside or outside their triangle) moved off their plane by 1e-12 x the
  // diameter. A line crosses the slab of thickness delta around the plane over
  // delta / |n_z| at most, so chords lie in [-roundoff, delta / |n_z| + roundoff]
  // (planes seen at |n_z| >= 0.05; roundoff as above).
  std::mt19937 rng(6001);
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  std::uniform_real_distribution<double> bary(-0.5, 1.5);
  Violations finite, negative, bound;
  long rays = 0, hit = 0;
  double minChord = 0.0;
  int cases = 0;
  while (cases < 4000)
  {
    P3 p[4];
    for (auto& v : p)
      for (double& c : v.x)
        c = uni(rng);
    const double u[3] = { p[1].x[0] - p[0].x[0], p[1].x[1] - p[0].x[1], p[1].x[2] - p[0].x[2] };
    const double v[3] = { p[2].x[0] - p[0].x[0], p[2].x[1] - p[0].x[1], p[2].x[2] - p[0].x[2] };
    double normal[3] = { u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2],
      u[0] * v[1] - u[1] * v[0] };
    const double nn = Norm(normal);
    if (!(nn > 1e-2))
      continue;
    for (double& c : normal)
      c /= nn;
    if (std::fabs(normal[2]) < 0.05)
      continue;
    const double b1 = bary(rng), b2 = bary(rng) * (1.0 - b1), b0 = 1.0 - b1 - b2;
    for (int c = 0; c < 3; ++c)
      p[3].x[c] = b0 * p[0].x[c] + b1 * p[1].x[c] + b2 * p[2].x[c];
    double diameter;
    Extent(p, 4, &diameter);
    const double offset = 1e-12 * diameter * (cases % 2 ? 1.0 : -1.0);
    for (int c = 0; c < 3; ++c)
      p[3].x[c] += offset * normal[c];
    const double extent = Extent(p, 4, nullptr);
    const double delta = std::fabs(offset);
    const double roundoff = 8 * kEps * extent * (1.0 + 1.0 / std::max(MinFaceNz(p), 1e-6));
    const std::string what = "tet " + std::to_string(cases);
    for (const auto& ray : CellRays(p, 4, rng, 12))
    {
      double in[1] = { 0.0 };
      const double chord = TetSample(p, ray.first, ray.second, in);
      ++rays;
      hit += chord > 0;
      finite.Add(std::isfinite(chord) && std::isfinite(in[0]) ? 0.0 : 1.0, 0.0, what);
      negative.Add(std::min(chord, 0.0), roundoff, what);
      bound.Add(std::max(chord - delta / std::fabs(normal[2]), 0.0), roundoff, what);
      minChord = std::min(minChord, chord / extent);
    }
    ++cases;
  }
  EXPECT_GT(hit, 10000);
  EXPECT_EQ(finite.Count, 0) << finite.Example;
  EXPECT_EQ(negative.Count, 0) << negative.Count << " of " << rays << " rays; worst "
                               << negative.Worst << " x roundoff, " << negative.Example;
  EXPECT_EQ(bound.Count, 0) << bound.Count << " of " << rays << " rays; worst " << bound.Worst
                            << " x roundoff, " << bound.Example;
  std::cout << "[ measured ] " << rays << " rays through 1e-12-flat tets: min chord / extent "
            << minChord << " (thickness 1e-12 x diameter)" << std::endl;
}

TEST(DegenerateCells, RandomJitteredHexahedraGiveBoundedFiniteChords)
{
  // 2000 hexahedra: the unit cube with every vertex jittered by up to 0.25 (non-planar
  // faces; some tets of the centroid cone inverted), under a random affine map; 36 rays
  // each (8 random, 8 vertices, 28 vertex-pair midpoints). Signed chords are finite,
  // >= -roundoff, <= the diameter, equal the integral of 1; every tet's own chord is
  // >= -roundoff.
  std::mt19937 rng(6100);
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  HexRayChecks checks;
  Violations longer, integral;
  int negativeWeights = 0;
  for (int n = 0; n < 2000; ++n)
  {
    const RandomAffine map(rng, uni);
    P3 p[8];
    for (int k = 0; k < 8; ++k)
    {
      double q[3];
      for (int c = 0; c < 3; ++c)
        q[c] = kCube[k][c] + 0.25 * uni(rng);
      map.Apply(q, p[k]);
    }
    double diameter;
    const double extent = Extent(p, 8, &diameter);
    const HexSampler hex(p);
    ASSERT_TRUE(hex.Ok) << "hex " << n;
    double nzMin = 1.0;
    for (int t = 0; t < hex.Cell.NumberOfTets; ++t)
    {
      negativeWeights += hex.Cell.Weights[t] < 0;
      P3 q[4];
      for (int k = 0; k < 4; ++k)
        for (int c = 0; c < 3; ++c)
          q[k].x[c] = hex.Cell.Points[hex.Cell.Tets[t][k]][c];
      nzMin = std::min(nzMin, MinFaceNz(q));
    }
    const double roundoff = 8 * kEps * extent * (1.0 + 1.0 / std::max(nzMin, 1e-6));
    const std::string what = "hex " + std::to_string(n);
    for (const auto& ray : CellRays(p, 8, rng, 8))
    {
      double in;
      const double chord = checks.Check(hex, ray, roundoff, what, in);
      longer.Add(std::max(chord - diameter, 0.0), 2 * roundoff, what);
      integral.Add(in - chord, 16 * kEps * extent, what);
    }
  }
  EXPECT_GT(negativeWeights, 0); // the jitter reaches cells that are not star-shaped
  EXPECT_EQ(checks.Finite.Count, 0) << checks.Finite.Example;
  EXPECT_EQ(checks.Negative.Count, 0) << checks.Negative.Example;
  EXPECT_EQ(checks.NegativeTet.Count, 0) << checks.NegativeTet.Example;
  EXPECT_EQ(longer.Count, 0) << longer.Example;
  EXPECT_EQ(integral.Count, 0) << integral.Example;
  std::cout << "[ measured ] " << checks.Rays << " rays through jittered hexahedra, " << negativeWeights
            << " inverted cone tets" << std::endl;
}

TEST(DegenerateCells, NearlyFlatHexahedraHaveTinyNonNegativeChords)
{
  // 1000 nearly degenerate hexahedra: the unit square's bottom vertices at heights in
  // [0, 0.5e-12], the top ones in [1e-12, 1.5e-12] (thin, not tangled), under a random
  // affine map: all eight vertices within 1.5e-12 (relative) of one plane. Its side faces
  // are 1e-12-thin quads. Signed chords and every tet's chord must lie in
  // [-roundoff, delta / |n_z| + roundoff] (delta the measured slab thickness, planes seen
  // at |n_z| >= 0.05).
  std::mt19937 rng(6101);
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  HexRayChecks checks;
  Violations bound;
  double worstChord = 0.0;
  int cases = 0;
  while (cases < 1000)
  {
    const RandomAffine map(rng, uni);
    const double(&A)[3][3] = map.A;
    const double ex[3] = { A[0][0], A[1][0], A[2][0] }, ey[3] = { A[0][1], A[1][1], A[2][1] };
    double normal[3] = { ex[1] * ey[2] - ex[2] * ey[1], ex[2] * ey[0] - ex[0] * ey[2],
      ex[0] * ey[1] - ex[1] * ey[0] };
    const double nn = Norm(normal);
    for (double& c : normal)
      c /= nn;
    if (std::fabs(normal[2]) < 0.05)
      continue;
    P3 p[8];
    for (int k = 0; k < 8; ++k)
    {
      const double q[3] = { kCube[k][0], kCube[k][1],
        1e-12 * ((k >= 4 ? 1.0 : 0.0) + 0.25 * (1.0 + uni(rng))) };
      map.Apply(q, p[k]);
    }
    double lo = 1e300, hi = -1e300;
    for (const P3& q : p)
    {
      const double dist = normal[0] * q.x[0] + normal[1] * q.x[1] + normal[2] * q.x[2];
      lo = std::min(lo, dist);
      hi = std::max(hi, dist);
    }
    const double delta = hi - lo;
    const double extent = Extent(p, 8, nullptr);
    const double roundoff = 8 * kEps * extent * (1.0 + 1.0 / std::fabs(normal[2]));
    const HexSampler hex(p);
    ASSERT_TRUE(hex.Ok) << "flat hex " << cases;
    const std::string what = "flat hex " + std::to_string(cases);
    for (const auto& ray : CellRays(p, 8, rng, 8))
    {
      double in;
      const double chord = checks.Check(hex, ray, roundoff, what, in);
      bound.Add(std::max(chord - delta / std::fabs(normal[2]), 0.0), 2 * roundoff, what);
      worstChord = std::max(worstChord, std::fabs(chord) / extent);
    }
    ++cases;
  }
  const long rays = checks.Rays;
  EXPECT_EQ(checks.Finite.Count, 0) << checks.Finite.Example;
  EXPECT_EQ(checks.Negative.Count, 0) << checks.Negative.Count << " of " << rays
                                      << " rays; worst " << checks.Negative.Worst
                                      << " x roundoff, " << checks.Negative.Example;
  EXPECT_EQ(checks.NegativeTet.Count, 0) << checks.NegativeTet.Count << " of " << rays
                                         << " rays; worst " << checks.NegativeTet.Worst
                                         << " x roundoff, " << checks.NegativeTet.Example;
  EXPECT_EQ(bound.Count, 0) << bound.Count << " of " << rays << " rays; worst " << bound.Worst
                            << " x roundoff, " << bound.Example;
  std::cout << "[ measured ] " << rays << " rays through 1.5e-12-flat hexahedra: max |chord| / "
            << "extent " << worstChord << std::endl;
}

TEST(DegenerateCells, NeedleTetChordIsTiny)
{
  // Minimal reproduction of the flat-hexahedron failures: one cone tet of a 1e-12-flat
  // hexahedron (vertices 0 and 2 are the two ends of a side edge, 3.3e-12 apart; vertex 3
  // is the cell's centroid), and a ray exactly through the projected midpoint of its long
  // edge 0-1. Every point of the tet lies within ~1e-12 of the plane through vertices
  // 0, 1, 3, seen at |n_z| ~ 0.5, so the chord is at most a few 1e-12.
  const P3 p[4] = { { { 1.9359320504417361e-14, -2.0966202438415109e-14, 3.3387346772017301e-13 } },
    { { 1.2969848504649575, 0.3312413734783452, -0.59616797287448964 } },
    { { 1.9146403798418733e-13, -2.073561300427308e-13, 3.3020147732406906e-12 } },
    { { 0.75254875251601105, 0.48260339794187912, -0.66035609147436691 } } };
  const double s = 0.6484924252324884, t = 0.16562068673916211;
  double in[1] = { 0.0 };
  const double chord = TetSample(p, s, t, in);
  EXPECT_GE(chord, -1e-14) << "chord " << chord;
  EXPECT_LE(chord, 1e-11) << "chord " << chord;
}
