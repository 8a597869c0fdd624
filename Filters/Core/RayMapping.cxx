#include "RayMapping.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>

namespace flowimaging
{

namespace
{
constexpr double kPi = 3.14159265358979323846;
constexpr double kDegreesPerRadian = 180.0 / kPi;

// ---- Polygons of the reference triangle -------------------------------------------------

// A convex polygon cut by at most 4 axis-aligned lines from a triangle has at most 7
// vertices; the capacity leaves room for vertices that rounding puts on both sides.
constexpr int kMaxVertices = 16;

struct Vertex
{
  double U, V; // reference coordinates (barycentrics of vertices 1 and 2)
  double C[2]; // image coordinates (x, y)
};

struct Polygon
{
  int N = 0;
  Vertex P[kMaxVertices];
  void Push(const Vertex& v)
  {
    if (this->N < kMaxVertices)
    {
      this->P[this->N++] = v;
    }
  }
};

// Sutherland-Hodgman split of `in` by the line C[axis] = c into lo (C[axis] < c) and hi
// (C[axis] >= c). A crossing edge's cut point is computed once, from its lower to its upper
// end, and shared by both parts, so lo and hi partition `in` to rounding; its C[axis] is
// set to c exactly. A vertex on the line belongs to hi only.
void Split(const Polygon& in, int axis, double c, Polygon& lo, Polygon& hi)
{
  lo.N = 0;
  hi.N = 0;
  for (int i = 0; i < in.N; ++i)
  {
    const Vertex& a = in.P[i];
    const Vertex& b = in.P[i + 1 < in.N ? i + 1 : 0];
    const double ga = a.C[axis] - c, gb = b.C[axis] - c;
    const bool aLow = ga < 0.0, bLow = gb < 0.0;
    if (aLow)
    {
      lo.Push(a);
    }
    else
    {
      hi.Push(a);
    }
    if (aLow != bLow)
    {
      const Vertex& l = aLow ? a : b;
      const Vertex& h = aLow ? b : a;
      const double gl = aLow ? ga : gb, gh = aLow ? gb : ga; // gl < 0 <= gh
      if (gh == 0.0)
      {
        lo.Push(h); // the cut is the upper end itself, already in hi
      }
      else
      {
        const double lambda = gl / (gl - gh); // in (0, 1]
        Vertex m;
        m.U = l.U + lambda * (h.U - l.U);
        m.V = l.V + lambda * (h.V - l.V);
        m.C[axis] = c;
        m.C[1 - axis] = l.C[1 - axis] + lambda * (h.C[1 - axis] - l.C[1 - axis]);
        lo.Push(m);
        hi.Push(m);
      }
    }
  }
}

// Twice the reference area A2 = sum of cross_i, and the moments Mu = 2 int u du dv =
// sum (u_i + u_i+1) cross_i / 3, Mv likewise (shoelace; the reference polygon is always
// counter-clockwise, whatever the image's orientation).
void Moments(const Polygon& p, bool moments, double* a2, double* mu, double* mv)
{
  double area = 0.0, su = 0.0, sv = 0.0;
  for (int i = 0; i < p.N; ++i)
  {
    const Vertex& a = p.P[i];
    const Vertex& b = p.P[i + 1 < p.N ? i + 1 : 0];
    const double cross = a.U * b.V - b.U * a.V;
    area += cross;
    if (moments)
    {
      su += (a.U + b.U) * cross;
      sv += (a.V + b.V) * cross;
    }
  }
  *a2 = area;
  *mu = su / 3.0;
  *mv = sv / 3.0;
}

// The j with line(j) <= v < line(j + 1), line(j) = origin + j step; -1 when v < line(0),
// n when v >= line(n) (half-open cells: the tie goes up). ClosedTop: the j with
// line(j) < v <= line(j + 1) instead, -1 when v <= line(0), n when v > line(n) (for the
// top or right extreme of a polygon: a vertex on a line adds no area above it). v finite;
// the estimate from the pixels per length is corrected against the lines themselves.
template <bool ClosedTop>
inline int CellIndex(double v, double origin, double step, double perLength, int n)
{
  const double q = (v - origin) * perLength;
  int j = q < 0.0 ? -1 : (q >= n ? n : static_cast<int>(q));
  if (ClosedTop)
  {
    while (j >= 0 && v <= origin + j * step)
    {
      --j;
    }
    while (j < n && v > origin + (j + 1) * step)
    {
      ++j;
    }
  }
  else
  {
    while (j >= 0 && v < origin + j * step)
    {
      --j;
    }
    while (j < n && v >= origin + (j + 1) * step)
    {
      ++j;
    }
  }
  return j;
}

bool PositiveFinite(double x)
{
  return x > 0.0 && std::isfinite(x);
}

// Compensated (Neumaier) sum: the light totals stay within a few ulps of the exact sum of
// their terms whatever their number, so that Source = Inside + Outside checks the
// partition of the triangles rather than the accumulation.
struct CompensatedSum
{
  double S = 0.0, C = 0.0;
  void Add(double x)
  {
    const double t = this->S + x;
    this->C += std::fabs(this->S) >= std::fabs(x) ? (this->S - t) + x : (x - t) + this->S;
    this->S = t;
  }
  double Value() const { return this->S + this->C; }
};
// The same on a (sum, compensation) pair of an array.
inline void Accumulate(double* pair, double x)
{
  const double t = pair[0] + x;
  pair[1] += std::fabs(pair[0]) >= std::fabs(x) ? (pair[0] - t) + x : (x - t) + pair[0];
  pair[0] = t;
}
} // namespace

// ---- IrradianceSplatter ---------------------------------------------------------------------

struct IrradianceSplatter::Piece : Polygon
{
};

IrradianceSplatter::IrradianceSplatter(
  const RayLattice& lattice, double width, double height, int nx, int ny)
{
  const double* weight = lattice.Weight;
  this->Initialize(lattice, 1, &weight, width, height, nx, ny);
}

IrradianceSplatter::IrradianceSplatter(const RayLattice& lattice, int channels,
  const double* const* channelWeights, double width, double height, int nx, int ny)
{
  this->Initialize(lattice, channels, channelWeights, width, height, nx, ny);
}

void IrradianceSplatter::Initialize(const RayLattice& lattice, int channels,
  const double* const* weights, double width, double height, int nx, int ny)
{
  this->Channels = std::max(channels, 1);
  this->Weights.assign(this->Channels, nullptr);
  for (int c = 0; c < channels && weights; ++c)
  {
    this->Weights[c] = weights[c];
  }
  this->SourceLight.assign(this->Channels, 0.0);
  this->BinOutside.assign(this->Channels, 0.0);
  this->BandStart.assign(1, 0);
  if (!(nx >= 1 && ny >= 1 && PositiveFinite(width) && PositiveFinite(height)))
  {
    return; // no image: no tasks
  }
  this->Width = width;
  this->Height = height;
  this->Nx = nx;
  this->Ny = ny;
  this->DX = width / nx;
  this->DY = height / ny;
  this->ColumnsPerLength = nx / width;
  this->RowsPerLength = ny / height;
  this->Tasks = (ny + RowsPerTask - 1) / RowsPerTask;
  this->BandStart.assign(this->Tasks + 1, 0);
  this->TaskInside.assign(std::size_t(this->Tasks) * this->Channels, 0.0);
  this->TaskOutside.assign(std::size_t(this->Tasks) * this->Channels, 0.0);

  const std::int64_t triangles =
    (lattice.Na >= 2 && lattice.Nb >= 2) ? 2 * std::int64_t(lattice.Na - 1) * (lattice.Nb - 1) : 0;
  if (triangles == 0 || triangles > std::int64_t(std::numeric_limits<std::uint32_t>::max()) ||
    !lattice.X || !lattice.Y)
  {
    return; // no light
  }
  this->Na = lattice.Na;
  this->Nb = lattice.Nb;
  this->X = lattice.X;
  this->Y = lattice.Y;
  this->Triangles = triangles;
  this->InverseCellsPerRow = 1.0 / (lattice.Na - 1);
  // A triangle's source area is DS DT / 2: L(T) = (LightScale / 2) x mean weight.
  this->LightScale = std::fabs(lattice.DS * lattice.DT) / (this->DX * this->DY);

  // Two passes in lattice order (counting sort): classify every triangle and count the
  // (triangle, task) entries, then fill them. The first also sums the source light and
  // the light decided without clipping (non-finite landing points; boxes off the image).
  std::vector<double> w(3 * std::size_t(this->Channels));
  std::vector<std::size_t> count(this->Tasks + 1, 0);
  std::vector<CompensatedSum> source(this->Channels), decided(this->Channels);
  const int last = this->Tasks - 1;
  // -1: skip (dark or decided); else the first task, *b1 the last.
  auto classify = [&](std::int64_t tri, int* b1) -> int {
    double x[3], y[3];
    bool varying = false, dark = false;
    const bool finite = this->LoadTriangle(tri, x, y, w.data(), &varying, &dark);
    if (dark)
    {
      return -1;
    }
    bool outside = !finite;
    int r0 = 0, r1 = 0, c0 = 0, c1 = 0;
    if (finite)
    {
      this->RowRange(y, &r0, &r1);
      this->ColumnRange(x, 3, &c0, &c1);
      outside = r1 < 0 || r0 >= this->Ny || c1 < 0 || c0 >= this->Nx;
    }
    for (int c = 0; c < this->Channels; ++c)
    {
      const double light = 0.5 * this->LightScale * (w[3 * c] + w[3 * c + 1] + w[3 * c + 2]) / 3.0;
      source[c].Add(light);
      if (outside)
      {
        decided[c].Add(light);
      }
    }
    if (outside)
    {
      return -1;
    }
    const int b0 = std::max(r0, 0) / RowsPerTask;
    *b1 = std::min(r1, this->Ny - 1) / RowsPerTask;
    return std::min(b0, last);
  };
  // Pass 1 keeps each triangle's code: -1 nothing to splat, -2 long, else
  // first task x LongSpanTasks + (tasks met - 1).
  // (Uninitialised: every entry is written; huge pages spare the faults of a large array.)
  const std::unique_ptr<std::int32_t, void (*)(void*)> codes(
    static_cast<std::int32_t*>(HugeAlloc(std::size_t(triangles) * sizeof(std::int32_t))), HugeFree);
  std::int32_t* code = codes.get();
  std::size_t longCount = 0;
  for (std::int64_t tri = 0; tri < triangles; ++tri)
  {
    int b1 = 0;
    const int b0 = classify(tri, &b1);
    std::int32_t& k = code[static_cast<std::size_t>(tri)];
    if (b0 < 0)
    {
      k = -1;
    }
    else if (b1 - b0 + 1 > LongSpanTasks)
    {
      k = -2;
      ++longCount;
    }
    else
    {
      k = b0 * LongSpanTasks + (b1 - b0);
      for (int b = b0; b <= b1; ++b)
      {
        ++count[b + 1];
      }
    }
  }
  for (int c = 0; c < this->Channels; ++c)
  {
    this->SourceLight[c] = source[c].Value();
    this->BinOutside[c] = decided[c].Value();
  }
  for (int b = 0; b < this->Tasks; ++b)
  {
    count[b + 1] += count[b];
  }
  this->BandStart = count;
  this->BandList.resize(count[this->Tasks]);
  this->LongList.reserve(longCount);
  for (std::int64_t tri = 0; tri < triangles; ++tri)
  {
    const std::int32_t k = code[static_cast<std::size_t>(tri)];
    if (k == -2)
    {
      this->LongList.push_back(std::uint32_t(tri));
    }
    else if (k >= 0)
    {
      const int b0 = k / LongSpanTasks, b1 = b0 + k % LongSpanTasks;
      for (int b = b0; b <= b1; ++b)
      {
        this->BandList[count[b]++] = std::uint32_t(tri);
      }
    }
  }
}

int IrradianceSplatter::GetNumberOfTasks() const
{
  return this->Tasks;
}

bool IrradianceSplatter::LoadTriangle(
  std::int64_t tri, double x[3], double y[3], double* w, bool* varying, bool* dark) const
{
  // Cell c = b (Na - 1) + a; T0 = (a, b), (a+1, b), (a+1, b+1); T1 = (a, b), (a+1, b+1), (a, b+1).
  // (b from the reciprocal of Na - 1, exact after the correction: cell < 2^31.)
  const std::int64_t cell = tri >> 1, row = this->Na - 1;
  std::int64_t b = static_cast<std::int64_t>(double(cell) * this->InverseCellsPerRow);
  std::int64_t a = cell - b * row;
  if (a < 0)
  {
    --b;
    a += row;
  }
  else if (a >= row)
  {
    ++b;
    a -= row;
  }
  const std::int64_t n00 = b * this->Na + a;
  std::int64_t id[3];
  id[0] = n00;
  if (tri & 1)
  {
    id[1] = n00 + this->Na + 1;
    id[2] = n00 + this->Na;
  }
  else
  {
    id[1] = n00 + 1;
    id[2] = n00 + this->Na + 1;
  }
  bool finite = true;
  for (int k = 0; k < 3; ++k)
  {
    x[k] = this->X[id[k]];
    y[k] = this->Y[id[k]];
    finite = finite && std::isfinite(x[k]) && std::isfinite(y[k]);
  }
  *varying = false;
  bool allZero = true;
  for (int c = 0; c < this->Channels; ++c)
  {
    const double* wc = this->Weights[c];
    for (int k = 0; k < 3; ++k)
    {
      w[3 * c + k] = wc ? wc[id[k]] : 1.0;
      allZero = allZero && w[3 * c + k] == 0.0;
    }
    *varying = *varying || w[3 * c] != w[3 * c + 1] || w[3 * c] != w[3 * c + 2];
  }
  *dark = allZero;
  return finite;
}

void IrradianceSplatter::RowRange(const double y[3], int* r0, int* r1) const
{
  const double lo = std::min(y[0], std::min(y[1], y[2]));
  const double hi = std::max(y[0], std::max(y[1], y[2]));
  const double origin = -0.5 * this->Height;
  *r0 = CellIndex<false>(lo, origin, this->DY, this->RowsPerLength, this->Ny);
  *r1 = std::max(*r0, CellIndex<true>(hi, origin, this->DY, this->RowsPerLength, this->Ny));
}

void IrradianceSplatter::ColumnRange(const double* x, int n, int* c0, int* c1) const
{
  double lo = x[0], hi = x[0];
  for (int k = 1; k < n; ++k)
  {
    lo = std::min(lo, x[k]);
    hi = std::max(hi, x[k]);
  }
  const double origin = -0.5 * this->Width;
  *c0 = CellIndex<false>(lo, origin, this->DX, this->ColumnsPerLength, this->Nx);
  *c1 = std::max(*c0, CellIndex<true>(hi, origin, this->DX, this->ColumnsPerLength, this->Nx));
}

// Light of a piece for every channel: (LightScale / 2) (w0 A2 + (w1 - w0) Mu + (w2 - w0) Mv)
// = LightScale x the integral of the interpolated weight over the piece in du dv.
void IrradianceSplatter::Deposit(
  const Piece& piece, const double* w, bool varying, double* values) const
{
  double a2, mu, mv;
  Moments(piece, varying, &a2, &mu, &mv);
  const double scale = 0.5 * this->LightScale;
  for (int c = 0; c < this->Channels; ++c)
  {
    const double* wc = w + 3 * c;
    values[c] = varying ? scale * (wc[0] * a2 + (wc[1] - wc[0]) * mu + (wc[2] - wc[0]) * mv)
                        : scale * wc[0] * a2;
  }
}

void IrradianceSplatter::SplatTasks(int begin, int end, double* irradiance) const
{
  std::vector<double*> images(this->Channels, nullptr);
  images[0] = irradiance;
  this->SplatChannelTasks(begin, end, images.data());
}

void IrradianceSplatter::SplatChannelTasks(int begin, int end, double* const* images) const
{
  begin = std::max(begin, 0);
  end = std::min(end, this->Tasks);
  std::vector<double> inside(2 * std::size_t(this->Channels)), outside(inside.size());
  for (int task = begin; task < end; ++task)
  {
    std::fill(inside.begin(), inside.end(), 0.0);
    std::fill(outside.begin(), outside.end(), 0.0);
    // Merge the task's own list with the long triangles, both in lattice order.
    const std::uint32_t* a = this->BandList.data() + this->BandStart[task];
    const std::uint32_t* aEnd = this->BandList.data() + this->BandStart[task + 1];
    const std::uint32_t* l = this->LongList.data();
    const std::uint32_t* lEnd = l + this->LongList.size();
    while (a < aEnd || l < lEnd)
    {
      const std::uint32_t tri = (l == lEnd || (a < aEnd && *a < *l)) ? *a++ : *l++;
      this->SplatTriangle(tri, task, images, inside.data(), outside.data());
    }
    for (int c = 0; c < this->Channels; ++c)
    {
      if (images[c])
      {
        this->TaskInside[std::size_t(task) * this->Channels + c] =
          inside[2 * c] + inside[2 * c + 1];
        this->TaskOutside[std::size_t(task) * this->Channels + c] =
          outside[2 * c] + outside[2 * c + 1];
      }
    }
  }
}

void IrradianceSplatter::SplatTriangle(
  std::int64_t tri, int task, double* const* images, double* inside, double* outside) const
{
  constexpr int kMaxChannelsOnStack = 8;
  double wStack[3 * kMaxChannelsOnStack], vStack[kMaxChannelsOnStack];
  std::vector<double> wHeap, vHeap;
  double* w = wStack;
  double* values = vStack;
  if (this->Channels > kMaxChannelsOnStack)
  {
    wHeap.resize(3 * std::size_t(this->Channels));
    vHeap.resize(this->Channels);
    w = wHeap.data();
    values = vHeap.data();
  }
  double x[3], y[3];
  bool varying = false, dark = false;
  this->LoadTriangle(tri, x, y, w, &varying, &dark); // binned triangles are finite
  int r0, r1;
  this->RowRange(y, &r0, &r1);
  // This task's rows; the first and last tasks also own the light below and above.
  const int rowBegin = task * RowsPerTask;
  const int rowEnd = std::min(this->Ny, rowBegin + RowsPerTask) - 1;
  const int jlo = task == 0 ? r0 : std::max(r0, rowBegin);
  const int jhi = task == this->Tasks - 1 ? r1 : std::min(r1, rowEnd);
  if (jlo > jhi)
  {
    return; // a long triangle that misses this task
  }
  if (r0 == r1 && r0 >= 0 && r0 < this->Ny)
  {
    int c0, c1;
    this->ColumnRange(x, 3, &c0, &c1);
    if (c0 == c1)
    {
      // Within one pixel (or one column outside): all of L(T) there, as summed in Source.
      const bool in = c0 >= 0 && c0 < this->Nx;
      const std::size_t pixel = std::size_t(r0) * this->Nx + c0;
      for (int c = 0; c < this->Channels; ++c)
      {
        const double light =
          0.5 * this->LightScale * (w[3 * c] + w[3 * c + 1] + w[3 * c + 2]) / 3.0;
        if (in)
        {
          if (images[c])
          {
            images[c][pixel] += light;
          }
          Accumulate(inside + 2 * c, light);
        }
        else
        {
          Accumulate(outside + 2 * c, light);
        }
      }
      return;
    }
  }

  // Polygons are cut in place of copies: the remainder alternates between two buffers.
  Piece buffer[2], rowPiece, column[2], cellPiece;
  Piece* rest = &buffer[0];
  Piece* spare = &buffer[1];
  rest->N = 3;
  const double ref[3][2] = { { 0.0, 0.0 }, { 1.0, 0.0 }, { 0.0, 1.0 } };
  for (int k = 0; k < 3; ++k)
  {
    rest->P[k].U = ref[k][0];
    rest->P[k].V = ref[k][1];
    rest->P[k].C[0] = x[k];
    rest->P[k].C[1] = y[k];
  }
  // Pixel lines s_i = -W/2 + i DX, t_j = -H/2 + j DY (the same expressions as CellIndex).
  const double s0 = -0.5 * this->Width, t0 = -0.5 * this->Height;
  if (jlo > r0)
  {
    Split(*rest, 1, t0 + jlo * this->DY, rowPiece, *spare); // the part below is another task's
    std::swap(rest, spare);
  }
  for (int j = jlo; j <= jhi; ++j)
  {
    const Piece* row = rest;
    if (j < r1)
    {
      Split(*rest, 1, t0 + (j + 1) * this->DY, rowPiece, *spare);
      std::swap(rest, spare);
      row = &rowPiece;
    }
    if (row->N < 3)
    {
      continue;
    }
    if (j < 0 || j >= this->Ny)
    {
      this->Deposit(*row, w, varying, values);
      for (int c = 0; c < this->Channels; ++c)
      {
        Accumulate(outside + 2 * c, values[c]);
      }
      continue;
    }
    // Walk the row piece's columns left to right.
    double xs[kMaxVertices];
    for (int k = 0; k < row->N; ++k)
    {
      xs[k] = row->P[k].C[0];
    }
    int c0, c1;
    this->ColumnRange(xs, row->N, &c0, &c1);
    const Piece* remainder = row;
    int next = 0;
    for (int i = c0; i <= c1; ++i)
    {
      const Piece* cell = remainder;
      if (i < c1)
      {
        Split(*remainder, 0, s0 + (i + 1) * this->DX, cellPiece, column[next]);
        remainder = &column[next];
        next ^= 1;
        cell = &cellPiece;
      }
      if (cell->N < 3)
      {
        continue;
      }
      this->Deposit(*cell, w, varying, values);
      if (i < 0 || i >= this->Nx)
      {
        for (int c = 0; c < this->Channels; ++c)
        {
          Accumulate(outside + 2 * c, values[c]);
        }
      }
      else
      {
        const std::size_t pixel = std::size_t(j) * this->Nx + i;
        for (int c = 0; c < this->Channels; ++c)
        {
          if (images[c])
          {
            images[c][pixel] += values[c];
          }
          Accumulate(inside + 2 * c, values[c]);
        }
      }
    }
  }
}

SplatTotals IrradianceSplatter::GetTotals() const
{
  return this->GetTotals(0);
}

SplatTotals IrradianceSplatter::GetTotals(int channel) const
{
  SplatTotals totals;
  if (channel < 0 || channel >= this->Channels)
  {
    return totals;
  }
  totals.Source = this->SourceLight[channel];
  CompensatedSum inside, outside;
  outside.Add(this->BinOutside[channel]);
  for (int task = 0; task < this->Tasks; ++task)
  {
    inside.Add(this->TaskInside[std::size_t(task) * this->Channels + channel]);
    outside.Add(this->TaskOutside[std::size_t(task) * this->Channels + channel]);
  }
  totals.Inside = inside.Value();
  totals.Outside = outside.Value();
  return totals;
}

// ---- Schlieren cutoffs ----------------------------------------------------------------------

bool DeflectionAngles(const double direction[3], double* epsS, double* epsT)
{
  const double dx = direction[0], dy = direction[1], dz = direction[2];
  if (!(dz < 0.0) || !std::isfinite(dx) || !std::isfinite(dy) || !std::isfinite(dz))
  {
    *epsS = *epsT = 0.0;
    return false;
  }
  *epsS = std::atan2(dx, -dz);
  *epsT = std::atan2(dy, -dz);
  return true;
}

bool CutoffDisplacement(
  double focalLength, const double direction[3], double* deltaS, double* deltaT)
{
  const double dx = direction[0], dy = direction[1], dz = direction[2];
  if (!(dz < 0.0) || !std::isfinite(dx) || !std::isfinite(dy) || !std::isfinite(dz))
  {
    *deltaS = *deltaT = 0.0;
    return false;
  }
  // Ideal lens: a parallel bundle of slope (dx, dy) / (-dz) focuses at f x slope.
  *deltaS = focalLength * (dx / -dz);
  *deltaT = focalLength * (dy / -dz);
  return std::isfinite(*deltaS) && std::isfinite(*deltaT);
}

namespace
{
// Displacement across an edge at angle theta (degrees): cos(theta) dS + sin(theta) dT.
double Across(double thetaDegrees, double deltaS, double deltaT)
{
  const double theta = thetaDegrees / kDegreesPerRadian;
  return std::cos(theta) * deltaS + std::sin(theta) * deltaT;
}
}

double KnifeEdgeWeightOfDisplacement(double deltaTheta, double sourceHeight, double cutoffHeight)
{
  // physics.md section 4: the edge leaves a height a + delta of the strip of height h.
  return std::clamp(1.0 + deltaTheta / cutoffHeight, 0.0, sourceHeight / cutoffHeight);
}

double KnifeEdgeWeight(const OpticsSettings& o, const double direction[3])
{
  double ds, dt;
  if (!CutoffDisplacement(o.FocalLength, direction, &ds, &dt))
  {
    return 0.0;
  }
  return KnifeEdgeWeightOfDisplacement(
    Across(o.KnifeEdgeAngle, ds, dt), o.SourceImageHeight, o.CutoffHeight);
}

double GradedFilterWeightOfDisplacement(double deltaTheta, double rampWidth, double sourceHeight)
{
  const double half = 0.5 * rampWidth;
  if (!(sourceHeight > 0.0))
  {
    // Point source: 2 T(delta), T(x) = clamp(1/2 + x / r, 0, 1).
    return 2.0 * std::clamp(0.5 + deltaTheta / rampWidth, 0.0, 1.0);
  }
  // tau = (1/h) int over [delta - h/2, delta + h/2] of T: the ramp's part (a linear
  // integrand, exact by the midpoint) plus the length beyond the ramp's top (T = 1).
  const double lo = deltaTheta - 0.5 * sourceHeight, hi = deltaTheta + 0.5 * sourceHeight;
  const double a = std::max(lo, -half), b = std::min(hi, half);
  const double onRamp = b > a ? (b - a) * (0.5 + 0.5 * (a + b) / rampWidth) : 0.0;
  const double beyond = std::max(0.0, hi - std::max(lo, half));
  return 2.0 * (onRamp + beyond) / sourceHeight;
}

double GradedFilterWeight(const OpticsSettings& o, double rampWidth, const double direction[3])
{
  double ds, dt;
  if (!CutoffDisplacement(o.FocalLength, direction, &ds, &dt))
  {
    return 0.0;
  }
  return GradedFilterWeightOfDisplacement(
    Across(o.KnifeEdgeAngle, ds, dt), rampWidth, o.SourceImageHeight);
}

void HSVToRGB(double hue, double saturation, double value, double rgb[3])
{
  const double s = std::clamp(saturation, 0.0, 1.0), v = std::clamp(value, 0.0, 1.0);
  double h = std::isfinite(hue) ? std::fmod(hue, 360.0) : 0.0;
  if (h < 0.0)
  {
    h += 360.0;
  }
  const double sector = h / 60.0; // H' in [0, 6]
  const int k = std::min(static_cast<int>(sector), 5);
  const double c = v * s;
  const double x = c * (1.0 - std::fabs(std::fmod(sector, 2.0) - 1.0));
  const double m = v - c;
  double r = 0.0, g = 0.0, b = 0.0;
  switch (k)
  {
    case 0: r = c; g = x; break;
    case 1: r = x; g = c; break;
    case 2: g = c; b = x; break;
    case 3: g = x; b = c; break;
    case 4: r = x; b = c; break;
    default: r = c; b = x; break;
  }
  rgb[0] = r + m;
  rgb[1] = g + m;
  rgb[2] = b + m;
}

void RainbowColour(double deltaS, double deltaT, double filterRadius, double rgb[3])
{
  if (!std::isfinite(deltaS) || !std::isfinite(deltaT))
  {
    rgb[0] = rgb[1] = rgb[2] = 0.0;
    return;
  }
  const double radius = std::hypot(deltaS, deltaT);
  const double hue = radius > 0.0 ? std::atan2(deltaT, deltaS) * kDegreesPerRadian : 0.0;
  const double saturation = radius > 0.0 ? std::min(radius / filterRadius, 1.0) : 0.0;
  HSVToRGB(hue, saturation, 1.0, rgb);
}

void ColourSchlierenRGB(
  double focalLength, double filterRadius, const double direction[3], double rgb[3])
{
  double ds, dt;
  if (!CutoffDisplacement(focalLength, direction, &ds, &dt))
  {
    rgb[0] = rgb[1] = rgb[2] = 0.0;
    return;
  }
  RainbowColour(ds, dt, filterRadius, rgb);
}

void RainbowLegend(int n, double* rgb)
{
  for (int j = 0; j < n; ++j)
  {
    const double v = double(2 * j + 1) / n - 1.0;
    for (int i = 0; i < n; ++i)
    {
      const double u = double(2 * i + 1) / n - 1.0;
      double* out = rgb + 3 * (std::size_t(j) * n + i);
      if (u * u + v * v <= 1.0)
      {
        RainbowColour(u, v, 1.0, out);
      }
      else
      {
        out[0] = out[1] = out[2] = 0.0;
      }
    }
  }
}

// ---- Background-oriented schlieren ----------------------------------------------------------

namespace
{
// SplitMix64's finaliser (a bijective 64-bit mixer), chained over the counter's words.
std::uint64_t Mix(std::uint64_t z)
{
  z += 0x9E3779B97F4A7C15ull;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}
std::uint64_t Hash(std::uint64_t seed, std::int64_t i, std::int64_t j, std::uint64_t k)
{
  std::uint64_t h = Mix(seed);
  h = Mix(h ^ static_cast<std::uint64_t>(i));
  h = Mix(h ^ static_cast<std::uint64_t>(j));
  return Mix(h ^ k);
}
// Uniform in [0, 1) from the top 53 bits.
double Uniform(std::uint64_t h)
{
  return double(h >> 11) * (1.0 / 9007199254740992.0);
}
constexpr double kCellsPerDiameter = 1.5; // L_c = 3 D / 2 = the dots' cut-off radius
constexpr double kMaxMeanDotsPerCell = 100.0;
constexpr double kMaxCellIndex = 4503599627370496.0; // 2^52
}

BackgroundPattern::BackgroundPattern(std::uint64_t seed, double dotDiameter, double dotsPerArea)
  : Seed(seed)
  , Diameter(dotDiameter)
  , Density(dotsPerArea)
  , CellSize(kCellsPerDiameter * dotDiameter)
  , MeanDotsPerCell(
      dotsPerArea * (kCellsPerDiameter * dotDiameter) * (kCellsPerDiameter * dotDiameter))
{
}

bool BackgroundPattern::Validate(std::string* error) const
{
  const char* message = nullptr;
  if (!PositiveFinite(this->Diameter))
  {
    message = "the dot diameter must be positive and finite";
  }
  else if (!(this->Density >= 0.0) || !std::isfinite(this->Density))
  {
    message = "the dot density must be non-negative and finite";
  }
  else if (!(this->MeanDotsPerCell <= kMaxMeanDotsPerCell))
  {
    message = "the dot density is too high (more than 100 dots per (1.5 D)^2)";
  }
  if (message && error)
  {
    *error = message;
  }
  return !message;
}

double BackgroundPattern::GetDotArea() const
{
  return kPi * this->Diameter * this->Diameter / 8.0;
}

int BackgroundPattern::DotsInCell(std::int64_t i, std::int64_t j) const
{
  const double m = this->MeanDotsPerCell;
  if (!(m > 0.0))
  {
    return 0;
  }
  // Poisson(m) by inversion of its distribution function.
  const double u = Uniform(Hash(this->Seed, i, j, 0));
  const int most = static_cast<int>(m + 20.0 * std::sqrt(m) + 20.0);
  double p = std::exp(-m), f = p;
  int k = 0;
  while (u >= f && k < most)
  {
    ++k;
    p *= m / k;
    f += p;
  }
  return k;
}

void BackgroundPattern::DotCentre(std::int64_t i, std::int64_t j, int k, double* p, double* q) const
{
  *p = (double(i) + Uniform(Hash(this->Seed, i, j, 2 * std::uint64_t(k) + 1))) * this->CellSize;
  *q = (double(j) + Uniform(Hash(this->Seed, i, j, 2 * std::uint64_t(k) + 2))) * this->CellSize;
}

double BackgroundPattern::Sum(double p, double q) const
{
  if (!std::isfinite(p) || !std::isfinite(q) || !(this->MeanDotsPerCell > 0.0))
  {
    return 0.0;
  }
  const double fi = std::floor(p / this->CellSize), fj = std::floor(q / this->CellSize);
  if (!(std::fabs(fi) < kMaxCellIndex && std::fabs(fj) < kMaxCellIndex))
  {
    return 0.0;
  }
  const std::int64_t ci = static_cast<std::int64_t>(fi), cj = static_cast<std::int64_t>(fj);
  // A dot reaches r = L_c (the cut-off): the 3 x 3 cells around the point hold them all.
  const double cut2 = this->CellSize * this->CellSize;
  const double k = 8.0 / (this->Diameter * this->Diameter); // exp(-8 r^2 / D^2)
  double sum = 0.0;
  for (std::int64_t j = cj - 1; j <= cj + 1; ++j)
  {
    for (std::int64_t i = ci - 1; i <= ci + 1; ++i)
    {
      const int n = this->DotsInCell(i, j);
      for (int d = 0; d < n; ++d)
      {
        double cp, cq;
        this->DotCentre(i, j, d, &cp, &cq);
        const double r2 = (p - cp) * (p - cp) + (q - cq) * (q - cq);
        if (r2 < cut2)
        {
          sum += std::exp(-k * r2);
        }
      }
    }
  }
  return sum;
}

double BackgroundPattern::Value(double p, double q) const
{
  return std::min(this->Sum(p, q), 1.0);
}

double SampleBackgroundImage(int width, int height, const double* values, double sizeP,
  double sizeQ, double p, double q)
{
  if (!(width >= 1 && height >= 1 && values && PositiveFinite(sizeP) && PositiveFinite(sizeQ)))
    return 0.0;
  // Outside the rectangle (its edges included in it), and NaN: black.
  if (!(std::fabs(p) <= 0.5 * sizeP && std::fabs(q) <= 0.5 * sizeQ))
    return 0.0;
  // Pixel coordinates, the centre of pixel (i, j) at (i, j), clamped to the outer centres.
  const double u = std::min(std::max((p + 0.5 * sizeP) * (width / sizeP) - 0.5, 0.0),
    double(width - 1));
  const double v = std::min(std::max((q + 0.5 * sizeQ) * (height / sizeQ) - 0.5, 0.0),
    double(height - 1));
  const int i = std::min(int(u), std::max(width - 2, 0));
  const int j = std::min(int(v), std::max(height - 2, 0));
  const double a = u - i, b = v - j;
  const int i1 = std::min(i + 1, width - 1), j1 = std::min(j + 1, height - 1);
  const double* row0 = values + std::size_t(j) * std::size_t(width);
  const double* row1 = values + std::size_t(j1) * std::size_t(width);
  return (1.0 - b) * ((1.0 - a) * row0[i] + a * row0[i1]) +
    b * ((1.0 - a) * row1[i] + a * row1[i1]);
}

BackgroundImage::BackgroundImage(
  int width, int height, const double* values, double sizeP, double sizeQ)
  : Width(width)
  , Height(height)
  , Values(values)
  , SizeP(sizeP)
  , SizeQ(sizeQ)
{
}

bool BackgroundImage::Validate(std::string* error) const
{
  const char* message = nullptr;
  if (!(this->Width >= 1 && this->Height >= 1) || !this->Values)
    message = "the background picture has no pixels";
  else if (!PositiveFinite(this->SizeP) || !PositiveFinite(this->SizeQ))
    message = "the background picture's size must be positive and finite";
  if (message && error)
    *error = message;
  return !message;
}

double BackgroundImage::Value(double p, double q) const
{
  return SampleBackgroundImage(
    this->Width, this->Height, this->Values, this->SizeP, this->SizeQ, p, q);
}

bool BOSGeometry::Validate(std::string* error) const
{
  const char* message = nullptr;
  if (!PositiveFinite(this->ObjectDistance) || !PositiveFinite(this->BackgroundDistance))
  {
    message = "the object and background distances must be positive and finite";
  }
  else if (!PositiveFinite(this->FocalLength) ||
    !(this->FocalLength < this->ObjectDistance + this->BackgroundDistance))
  {
    message = "the focal length must be positive and shorter than the camera-to-background "
              "distance";
  }
  if (message && error)
  {
    *error = message;
  }
  return !message;
}

double BOSGeometry::BackgroundMagnification() const
{
  return this->ObjectDistance / (this->ObjectDistance + this->BackgroundDistance);
}

double BOSGeometry::ObjectPlaneDisplacement(double eps) const
{
  return -this->BackgroundMagnification() * this->BackgroundDistance * std::tan(eps);
}

double BOSGeometry::SensorDisplacement(double eps) const
{
  return -this->FocalLength * this->BackgroundDistance * std::tan(eps) /
    (this->ObjectDistance + this->BackgroundDistance - this->FocalLength);
}

void BOSDisplacementPixels(const BOSGeometry& g, double pixelWidth, double pixelHeight,
  std::size_t n, const double* epsS, const double* epsT, double* di, double* dj)
{
  for (std::size_t r = 0; r < n; ++r)
  {
    di[r] = g.ObjectPlaneDisplacement(epsS ? epsS[r] : 0.0) / pixelWidth;
    dj[r] = g.ObjectPlaneDisplacement(epsT ? epsT[r] : 0.0) / pixelHeight;
  }
}

void BOSBackgroundPositions(const BOSGeometry& g, double width, double height, int nx, int ny,
  int k, const double* epsS, const double* epsT, double* p, double* q)
{
  const int ns = nx * k, nt = ny * k;
  const double ds = width / ns, dt = height / nt;
  const double toBackground = (g.ObjectDistance + g.BackgroundDistance) / g.ObjectDistance; // 1 / M
  const double zd = g.BackgroundDistance;
  for (int b = 0; b < nt; ++b)
  {
    const double t = -0.5 * height + (b + 0.5) * dt;
    for (int a = 0; a < ns; ++a)
    {
      const double s = -0.5 * width + (a + 0.5) * ds;
      const std::size_t r = std::size_t(b) * ns + a;
      // P = x / M + Z_D tan(eps)
      p[r] = s * toBackground + (epsS ? zd * std::tan(epsS[r]) : 0.0);
      q[r] = t * toBackground + (epsT ? zd * std::tan(epsT[r]) : 0.0);
    }
  }
}

namespace
{
// Pixel (i, j) = the mean of the background's Value over its k x k samples.
template <typename Background>
void RenderSamples(const Background& background, int nx, int ny, int k, const double* p,
  const double* q, double* image)
{
  const std::size_t ns = std::size_t(nx) * k;
  const double mean = 1.0 / (double(k) * k);
  for (int j = 0; j < ny; ++j)
  {
    for (int i = 0; i < nx; ++i)
    {
      double sum = 0.0;
      for (int v = 0; v < k; ++v)
      {
        for (int u = 0; u < k; ++u)
        {
          const std::size_t r = (std::size_t(k) * j + v) * ns + std::size_t(k) * i + u;
          sum += background.Value(p[r], q[r]);
        }
      }
      image[std::size_t(j) * nx + i] = sum * mean;
    }
  }
}
} // namespace

void RenderBackground(const BackgroundPattern& pattern, int nx, int ny, int k, const double* p,
  const double* q, double* image)
{
  RenderSamples(pattern, nx, ny, k, p, q, image);
}

void RenderBackground(const BackgroundImage& picture, int nx, int ny, int k, const double* p,
  const double* q, double* image)
{
  RenderSamples(picture, nx, ny, k, p, q, image);
}

double ApertureBlurDiameter(const BOSGeometry& g, double fNumber)
{
  if (!(fNumber > 0.0))
    return 0.0;
  return (g.FocalLength / fNumber) * g.BackgroundDistance / (g.ObjectDistance + g.BackgroundDistance);
}

void ApertureOffsets(int n, double diameter, double* ds, double* dt)
{
  constexpr double kGoldenAngle = 2.39996322972865332; // pi (3 - sqrt 5), rad
  for (int i = 0; i < n; ++i)
  {
    const double r = 0.5 * diameter * std::sqrt((i + 0.5) / n);
    ds[i] = r * std::cos(i * kGoldenAngle);
    dt[i] = r * std::sin(i * kGoldenAngle);
  }
}

namespace
{
// RenderApertureBackground over either background (its Value(p, q)).
template <typename Background>
void ApertureSamples(const BOSGeometry& g, const Background& background,
  double width, double height, int nx, int ny, const double* epsS, const double* epsT, int n,
  const double* ds, const double* dt, double pixelWidth, double pixelHeight, int j0, int j1,
  double* image, double* di, double* dj)
{
  const double m = g.BackgroundMagnification();
  const double zd = g.BackgroundDistance;
  const double pitchS = width / nx, pitchT = height / ny;
  // eps at (s, t) bilinear between the rays (ray (i, j) at fractional index (i, j)),
  // constant beyond the outer rays.
  const auto sample = [&](const double* eps, double fi, double fj) {
    fi = std::min(std::max(fi, 0.0), double(nx - 1));
    fj = std::min(std::max(fj, 0.0), double(ny - 1));
    const int i = std::min(int(fi), std::max(nx - 2, 0)), j = std::min(int(fj), std::max(ny - 2, 0));
    const double u = nx > 1 ? fi - i : 0.0, v = ny > 1 ? fj - j : 0.0;
    const int i1 = std::min(i + 1, nx - 1), j1 = std::min(j + 1, ny - 1);
    const double* r0 = eps + std::size_t(j) * nx;
    const double* r1 = eps + std::size_t(j1) * nx;
    return (1 - v) * ((1 - u) * r0[i] + u * r0[i1]) + v * ((1 - u) * r1[i] + u * r1[i1]);
  };
  const double weight = 1.0 / n;
  for (int j = j0; j < j1; ++j)
    for (int i = 0; i < nx; ++i)
    {
      const double s = -0.5 * width + (i + 0.5) * pitchS;
      const double t = -0.5 * height + (j + 0.5) * pitchT;
      double brightness = 0.0, shiftS = 0.0, shiftT = 0.0;
      for (int k = 0; k < n; ++k)
      {
        const double fi = i + ds[k] / pitchS, fj = j + dt[k] / pitchT;
        const double ts = std::tan(sample(epsS, fi, fj)), tt = std::tan(sample(epsT, fi, fj));
        brightness += background.Value(s / m + zd * ts, t / m + zd * tt);
        shiftS += ts;
        shiftT += tt;
      }
      const std::size_t p = std::size_t(j) * nx + i;
      image[p] = brightness * weight;
      di[p] = -m * zd * shiftS * weight / pixelWidth;
      dj[p] = -m * zd * shiftT * weight / pixelHeight;
    }
}
} // namespace

void RenderApertureBackground(const BOSGeometry& g, const BackgroundPattern& pattern,
  double width, double height, int nx, int ny, const double* epsS, const double* epsT, int n,
  const double* ds, const double* dt, double pixelWidth, double pixelHeight, int j0, int j1,
  double* image, double* di, double* dj)
{
  ApertureSamples(g, pattern, width, height, nx, ny, epsS, epsT, n, ds, dt, pixelWidth,
    pixelHeight, j0, j1, image, di, dj);
}

void RenderApertureBackground(const BOSGeometry& g, const BackgroundImage& picture,
  double width, double height, int nx, int ny, const double* epsS, const double* epsT, int n,
  const double* ds, const double* dt, double pixelWidth, double pixelHeight, int j0, int j1,
  double* image, double* di, double* dj)
{
  ApertureSamples(g, picture, width, height, nx, ny, epsS, epsT, n, ds, dt, pixelWidth,
    pixelHeight, j0, j1, image, di, dj);
}

} // namespace flowimaging
