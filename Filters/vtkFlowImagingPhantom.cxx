#include "vtkFlowImagingPhantom.h"

#include "vtkCellArray.h"
#include "vtkCellData.h"
#include "vtkCompositeDataSet.h"
#include "vtkDataSetAttributes.h"
#include "vtkDoubleArray.h"
#include "vtkIdTypeArray.h"
#include "vtkImageData.h"
#include "vtkInformation.h"
#include "vtkInformationVector.h"
#include "vtkIntArray.h"
#include "vtkMultiBlockDataSet.h"
#include "vtkNew.h"
#include "vtkObjectFactory.h"
#include "vtkPointData.h"
#include "vtkPoints.h"
#include "vtkSMPTools.h"
#include "vtkSmartPointer.h"
#include "vtkStreamingDemandDrivenPipeline.h"
#include "vtkStructuredGrid.h"
#include "vtkUnsignedCharArray.h"
#include "vtkUnstructuredGrid.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <string>
#include <utility>
#include <vector>

vtkStandardNewMacro(vtkFlowImagingPhantom);

namespace
{
constexpr double kPi = 3.14159265358979323846;

// Yin-Yang Shell: the margin delta (rad) added to the nominal Yin patch
// |phi| <= 3 pi/4, |theta| <= pi/4 on every side. The nominal patches only
// touch along their edges; with the margin every direction lies at least
// delta inside one patch, so the two overlap everywhere, corners included.
constexpr double kYinYangMargin = 0.1;
constexpr double kYinPhiMax = 0.75 * kPi + kYinYangMargin;   // longitude half-range (rad)
constexpr double kYinThetaMax = 0.25 * kPi + kYinYangMargin; // latitude half-range (rad)

// Blanked overset boxes: the hole is FineBoxBounds shrunk by this many coarse
// lattice spacings on each side. The coarse points between the hole and the
// fine box faces stay valid, so the valid coarse cells reach into the fine
// box by a fringe 0.5 to 1.5 spacings wide, and the blocks overlap there.
constexpr double kHoleInsetSpacings = 1.5;

// Billig's bow shock of the Hypersonic Sphere and its Rankine-Hugoniot jump
// (see the class description), with the constants computed once.
struct BowShock
{
  bool Valid;      // false: parameters RequestData rejects (density NaN)
  double Flow[3];  // unit free-stream direction f
  double Radius;   // R
  double Standoff; // Delta = 0.143 R exp(3.24 / M^2)
  double Rc;       // Rc = 1.143 R exp(0.54 / (M - 1)^1.2)
  double B;        // Rc^2 (M^2 - 1) = Rc^2 cot^2(beta)
  double Mach2;    // M^2
  double Gamma;

  void Init(double radius, double mach, double gamma, const double flow[3])
  {
    const double norm =
      std::sqrt(flow[0] * flow[0] + flow[1] * flow[1] + flow[2] * flow[2]);
    this->Radius = radius;
    this->Gamma = gamma;
    this->Mach2 = mach * mach;
    this->Standoff = 0.143 * radius * std::exp(3.24 / this->Mach2);
    this->Rc = 1.143 * radius * std::exp(0.54 / std::pow(mach - 1.0, 1.2));
    this->B = this->Rc * this->Rc * (this->Mach2 - 1.0);
    for (int a = 0; a < 3; ++a)
    {
      this->Flow[a] = norm > 0.0 ? flow[a] / norm : 0.0;
    }
    this->Valid = radius > 0.0 && mach > 1.0 && std::isfinite(mach) && gamma > 1.0 &&
      gamma <= 5.0 / 3.0 + 1e-6 && norm > 0.0 && std::isfinite(norm) &&
      std::isfinite(this->Standoff) && std::isfinite(this->Rc) && std::isfinite(this->B) &&
      this->B > 0.0;
  }

  // Shock position x_s(y) upstream of the centre at distance y from the axis:
  // R + Delta - Rc cot^2(beta) [sqrt(1 + u) - 1], u = y^2 tan^2(beta) / Rc^2,
  // written as R + Delta - y^2 / (Rc (1 + sqrt(1 + u))) (no cancellation).
  double ShockX(double y2) const
  {
    const double u = y2 / this->B;
    return this->Radius + this->Standoff - y2 / (this->Rc * (1.0 + std::sqrt(1.0 + u)));
  }

  // rho / rho_inf at offset d = p - c from the sphere centre.
  double Ratio(const double d[3]) const
  {
    if (!this->Valid)
    {
      return std::numeric_limits<double>::quiet_NaN();
    }
    const double r2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
    if (r2 < this->Radius * this->Radius)
    {
      return 1.0; // the body: rho_inf, not imaged as opaque
    }
    const double x = -(d[0] * this->Flow[0] + d[1] * this->Flow[1] + d[2] * this->Flow[2]);
    const double y2 = std::max(r2 - x * x, 0.0);
    if (x > this->ShockX(y2))
    {
      return 1.0; // free stream, upstream of the shock
    }
    // Normal Mach number of the shock point with the same y:
    // Mn^2 = M^2 sin^2(theta) = M^2 (B + y^2) / (B + M^2 y^2).
    const double mn2 = this->Mach2 * (this->B + y2) / (this->B + this->Mach2 * y2);
    return (this->Gamma + 1.0) * mn2 / ((this->Gamma - 1.0) * mn2 + 2.0);
  }
};

// The closed-form objects of Documentation/physics.md section 8 (the settings they need).
struct DensityModel
{
  int Type;
  double Amplitude;
  double Background;
  double Center[3];
  double Width;
  double Widths[3];
  double ShellInner2; // SPHERICAL_SHELL only: r_i^2
  double ShellOuter2; // r_o^2
  BowShock Shock;     // HYPERSONIC_SPHERE only
  double Direction[3]; // LINEAR_GRADIENT only: the unit FlowDirection

  double operator()(const double x[3]) const
  {
    const double dx = x[0] - this->Center[0];
    const double dy = x[1] - this->Center[1];
    const double dz = x[2] - this->Center[2];
    double excess = 0.0;
    switch (this->Type)
    {
      case vtkFlowImagingPhantom::ANISOTROPIC_GAUSSIAN:
        // A exp(-((x-cx)^2/sx^2 + (y-cy)^2/sy^2 + (z-cz)^2/sz^2))
        excess = this->Amplitude *
          std::exp(-(dx * dx / (this->Widths[0] * this->Widths[0]) +
            dy * dy / (this->Widths[1] * this->Widths[1]) +
            dz * dz / (this->Widths[2] * this->Widths[2])));
        break;
      case vtkFlowImagingPhantom::UNIFORM_SPHERE:
        // A where |x - c| < R, else 0
        excess =
          std::sqrt(dx * dx + dy * dy + dz * dz) < this->Width ? this->Amplitude : 0.0;
        break;
      case vtkFlowImagingPhantom::SPHERICAL_SHELL:
      {
        // A w^2, w = 4 (r_o^2 - r^2)(r^2 - r_i^2) / (r_o^2 - r_i^2)^2 for
        // r_i <= r <= r_o, else 0 (compared as squares: no sqrt).
        const double r2 = dx * dx + dy * dy + dz * dz;
        if (r2 >= this->ShellInner2 && r2 <= this->ShellOuter2)
        {
          const double span = this->ShellOuter2 - this->ShellInner2;
          const double w =
            4.0 * (this->ShellOuter2 - r2) * (r2 - this->ShellInner2) / (span * span);
          excess = this->Amplitude * w * w;
        }
        break;
      }
      case vtkFlowImagingPhantom::LUNEBURG_LENS:
      {
        // A (sqrt(2 - r^2/R^2) - 1) / (sqrt(2) - 1) where r < R, else 0
        const double q = (dx * dx + dy * dy + dz * dz) / (this->Width * this->Width);
        if (q < 1.0)
          excess = this->Amplitude * (std::sqrt(2.0 - q) - 1.0) / (std::sqrt(2.0) - 1.0);
        break;
      }
      case vtkFlowImagingPhantom::LINEAR_GRADIENT:
        // A ((x - c) . f) / w
        excess = this->Amplitude *
          (dx * this->Direction[0] + dy * this->Direction[1] + dz * this->Direction[2]) /
          this->Width;
        break;
      case vtkFlowImagingPhantom::HYPERSONIC_SPHERE:
      {
        // rho_inf * r: r = 1 upstream of the shock and in the body, the
        // oblique-shock ratio of the shock point with the same y elsewhere.
        const double d[3] = { dx, dy, dz };
        return this->Background * this->Shock.Ratio(d);
      }
      case vtkFlowImagingPhantom::GAUSSIAN:
      default:
        // A exp(-|x - c|^2 / sigma^2)
        excess =
          this->Amplitude * std::exp(-(dx * dx + dy * dy + dz * dz) / (this->Width * this->Width));
        break;
    }
    return this->Background + excess;
  }
};

DensityModel MakeDensityModel(int type, double amplitude, double background,
  const double center[3], double width, const double widths[3], const double shellRadii[2],
  double mach, double gamma, const double flow[3])
{
  DensityModel model;
  model.Type = type;
  model.Amplitude = amplitude;
  model.Background = background;
  model.Width = width;
  model.ShellInner2 = shellRadii[0] * shellRadii[0];
  model.ShellOuter2 = shellRadii[1] * shellRadii[1];
  for (int a = 0; a < 3; ++a)
  {
    model.Center[a] = center[a];
    model.Widths[a] = widths[a];
  }
  const double norm = std::sqrt(flow[0] * flow[0] + flow[1] * flow[1] + flow[2] * flow[2]);
  for (int a = 0; a < 3; ++a)
    model.Direction[a] = norm > 0.0 ? flow[a] / norm : 0.0;
  model.Shock.Valid = false;
  if (type == vtkFlowImagingPhantom::HYPERSONIC_SPHERE)
  {
    model.Shock.Init(width, mach, gamma, flow);
  }
  return model;
}

// The warped lattice. All point positions of the curvilinear and tetrahedral
// grids go through Point(), so a lattice point shared by two blocks gets
// bitwise identical coordinates in both.
struct LatticeMap
{
  double Lo[3];
  double Hi[3];
  double Len[3];
  int Dims[3];
  double Amplitude; // WarpAmplitude; 0 for no warp

  void Point(int i, int j, int k, double x[3]) const
  {
    const int idx[3] = { i, j, k };
    double xi[3];
    bool boundary = false;
    for (int a = 0; a < 3; ++a)
    {
      xi[a] = static_cast<double>(idx[a]) / static_cast<double>(this->Dims[a] - 1);
      // The last point is exactly Hi so that the union bounds are exactly Bounds.
      x[a] = idx[a] >= this->Dims[a] - 1 ? this->Hi[a] : this->Lo[a] + xi[a] * this->Len[a];
      boundary = boundary || idx[a] <= 0 || idx[a] >= this->Dims[a] - 1;
    }
    if (boundary || this->Amplitude == 0.0)
    {
      // The displacement vanishes on the boundary: exactly, not sin(pi) ~ 1e-16.
      return;
    }
    double s1[3], s2[3];
    for (int a = 0; a < 3; ++a)
    {
      s1[a] = std::sin(kPi * xi[a]);
      s2[a] = std::sin(2.0 * kPi * xi[a]);
    }
    // dx = a Lx/2 sin(pi xi) sin(2 pi eta) sin(pi zeta), and cyclic variants.
    x[0] += this->Amplitude * 0.5 * this->Len[0] * (s1[0] * s2[1] * s1[2]);
    x[1] += this->Amplitude * 0.5 * this->Len[1] * (s2[0] * s1[1] * s1[2]);
    x[2] += this->Amplitude * 0.5 * this->Len[2] * (s1[0] * s1[1] * s2[2]);
  }
};

// The lattice of Bounds and Dimensions warped by WarpAmplitude.
LatticeMap MakeLatticeMap(const double bounds[6], const int dims[3], double warpAmplitude)
{
  LatticeMap map;
  for (int a = 0; a < 3; ++a)
  {
    map.Lo[a] = bounds[2 * a];
    map.Hi[a] = bounds[2 * a + 1];
    map.Len[a] = map.Hi[a] - map.Lo[a];
    map.Dims[a] = dims[a];
  }
  map.Amplitude = warpAmplitude;
  return map;
}

// A patch of the Yin-Yang Shell grid (see the class description): lattice
// point (i, j, k) at longitude phi_i, latitude theta_j and radius r_k, each
// uniform with exact end points; Yang is Yin mapped by (x, y, z) -> (-x, z, y)
// relative to the centre.
struct ShellPatchMap
{
  double Center[3];
  double Radii[2]; // r_i, r_o
  int Dims[3];
  bool Yang;

  // Index n of `dims` uniform points over [lo, hi]; the last one exactly hi.
  static double Uniform(double lo, double hi, int n, int dims)
  {
    const double t = static_cast<double>(n) / static_cast<double>(dims - 1);
    return n >= dims - 1 ? hi : lo + t * (hi - lo);
  }

  void Point(int i, int j, int k, double x[3]) const
  {
    const double phi = Uniform(-kYinPhiMax, kYinPhiMax, i, this->Dims[0]);
    const double theta = Uniform(-kYinThetaMax, kYinThetaMax, j, this->Dims[1]);
    const double r = Uniform(this->Radii[0], this->Radii[1], k, this->Dims[2]);
    // x - c = (r cos(theta) cos(phi), r cos(theta) sin(phi), r sin(theta)):
    // (phi, theta, r) along (i, j, k) is right-handed, so cells are positive.
    const double rc = r * std::cos(theta);
    const double d[3] = { rc * std::cos(phi), rc * std::sin(phi), r * std::sin(theta) };
    if (this->Yang)
    {
      // (x, y, z) -> (-x, z, y): a rotation (determinant +1), its own inverse.
      x[0] = this->Center[0] - d[0];
      x[1] = this->Center[1] + d[2];
      x[2] = this->Center[2] + d[1];
    }
    else
    {
      x[0] = this->Center[0] + d[0];
      x[1] = this->Center[1] + d[1];
      x[2] = this->Center[2] + d[2];
    }
  }
};

// Point ranges [lo[a], hi[a]] (inclusive) of a sub-lattice.
struct PointRange
{
  int Lo[3];
  int Hi[3];
  int Size(int a) const { return this->Hi[a] - this->Lo[a] + 1; }
  vtkIdType NumberOfPoints() const
  {
    return static_cast<vtkIdType>(this->Size(0)) * this->Size(1) * this->Size(2);
  }
};

// The whole lattice of dims points.
PointRange FullRange(const int dims[3])
{
  PointRange r;
  for (int a = 0; a < 3; ++a)
  {
    r.Lo[a] = 0;
    r.Hi[a] = dims[a] - 1;
  }
  return r;
}

// Fills xyz (3 * NumberOfPoints doubles, i fastest) with the points of range
// r of a map (LatticeMap or ShellPatchMap: anything with Point(i, j, k, x)).
template <typename Map>
void FillLatticePoints(const Map& map, const PointRange& r, double* xyz)
{
  const vtkIdType ni = r.Size(0);
  const vtkIdType nij = ni * r.Size(1);
  vtkSMPTools::For(0, r.NumberOfPoints(), [&](vtkIdType begin, vtkIdType end) {
    for (vtkIdType id = begin; id < end; ++id)
    {
      const int k = r.Lo[2] + static_cast<int>(id / nij);
      const vtkIdType rem = id % nij;
      const int j = r.Lo[1] + static_cast<int>(rem / ni);
      const int i = r.Lo[0] + static_cast<int>(rem % ni);
      map.Point(i, j, k, xyz + 3 * id);
    }
  });
}

// A "Density" array evaluated at the given points.
vtkSmartPointer<vtkDoubleArray> MakeDensity(
  const DensityModel& model, vtkIdType n, const double* xyz)
{
  auto density = vtkSmartPointer<vtkDoubleArray>::New();
  density->SetName("Density");
  density->SetNumberOfComponents(1);
  density->SetNumberOfTuples(n);
  double* rho = density->GetPointer(0);
  vtkSMPTools::For(0, n, [&](vtkIdType begin, vtkIdType end) {
    for (vtkIdType id = begin; id < end; ++id)
    {
      rho[id] = model(xyz + 3 * id);
    }
  });
  return density;
}

template <typename Map>
vtkSmartPointer<vtkPoints> MakeLatticePoints(const Map& map, const PointRange& r)
{
  auto points = vtkSmartPointer<vtkPoints>::New();
  points->SetDataTypeToDouble();
  points->SetNumberOfPoints(r.NumberOfPoints());
  auto* coords = vtkDoubleArray::SafeDownCast(points->GetData());
  FillLatticePoints(map, r, coords->GetPointer(0));
  return points;
}

// A vtkStructuredGrid over the points of range r of a map, with "Density".
template <typename Map>
vtkSmartPointer<vtkStructuredGrid> MakeStructuredBlock(
  const Map& map, const PointRange& r, const DensityModel& model)
{
  auto grid = vtkSmartPointer<vtkStructuredGrid>::New();
  grid->SetDimensions(r.Size(0), r.Size(1), r.Size(2));
  vtkSmartPointer<vtkPoints> points = MakeLatticePoints(map, r);
  grid->SetPoints(points);
  const double* xyz = vtkDoubleArray::SafeDownCast(points->GetData())->GetPointer(0);
  grid->GetPointData()->SetScalars(MakeDensity(model, r.NumberOfPoints(), xyz));
  return grid;
}

// PLOT3D-style blanking of the blanked overset kind (see the class
// description): point array "IBlank", 0 at the points strictly inside the
// open box hole = (lo, hi) per axis and 1 elsewhere, and the cell ghost array
// with HIDDENCELL for every cell that has a hole vertex (VTK's PLOT3D reader
// rule). hole == nullptr: nothing blanked (IBlank 1, ghosts 0), as on the
// fine box.
void AddBlanking(vtkStructuredGrid* grid, const double* hole)
{
  int dims[3];
  grid->GetDimensions(dims);
  const vtkIdType n = grid->GetNumberOfPoints();
  const double* xyz =
    vtkDoubleArray::SafeDownCast(grid->GetPoints()->GetData())->GetPointer(0);
  vtkNew<vtkIntArray> iblank;
  iblank->SetName("IBlank");
  iblank->SetNumberOfComponents(1);
  iblank->SetNumberOfTuples(n);
  int* ib = iblank->GetPointer(0);
  vtkSMPTools::For(0, n, [&](vtkIdType begin, vtkIdType end) {
    for (vtkIdType id = begin; id < end; ++id)
    {
      const double* x = xyz + 3 * id;
      const bool inHole = hole && hole[0] < x[0] && x[0] < hole[1] && hole[2] < x[1] &&
        x[1] < hole[3] && hole[4] < x[2] && x[2] < hole[5];
      ib[id] = inHole ? 0 : 1;
    }
  });

  const vtkIdType ni = dims[0];
  const vtkIdType nj = dims[1];
  const vtkIdType ci = ni - 1;
  const vtkIdType cj = nj - 1;
  const vtkIdType numCells = ci * cj * (dims[2] - 1);
  vtkNew<vtkUnsignedCharArray> ghosts;
  ghosts->SetName(vtkDataSetAttributes::GhostArrayName());
  ghosts->SetNumberOfComponents(1);
  ghosts->SetNumberOfTuples(numCells);
  unsigned char* ghost = ghosts->GetPointer(0);
  vtkSMPTools::For(0, numCells, [&](vtkIdType begin, vtkIdType end) {
    for (vtkIdType c = begin; c < end; ++c)
    {
      const vtkIdType i = c % ci;
      const vtkIdType j = (c / ci) % cj;
      const vtkIdType k = c / (ci * cj);
      bool hidden = false;
      for (int corner = 0; corner < 8 && !hidden; ++corner)
      {
        const vtkIdType p = (i + (corner & 1)) +
          ni * ((j + ((corner >> 1) & 1)) + nj * (k + ((corner >> 2) & 1)));
        hidden = ib[p] == 0;
      }
      ghost[c] = hidden ? static_cast<unsigned char>(vtkDataSetAttributes::HIDDENCELL) : 0;
    }
  });
  grid->GetPointData()->AddArray(iblank);
  grid->GetCellData()->AddArray(ghosts);
}

// Share of piece p of P in [0, n): [p*n/P, (p+1)*n/P).
void PieceShare(vtkIdType n, int piece, int numPieces, vtkIdType& begin, vtkIdType& end)
{
  begin = n * piece / numPieces;
  end = n * (piece + 1) / numPieces;
}

// The axis with the most cells (ties: the later axis); the slab axis for
// splitting a single block between pieces.
int SlabAxis(const int dims[3])
{
  int axis = 2;
  for (int a = 1; a >= 0; --a)
  {
    if (dims[a] > dims[axis])
    {
      axis = a;
    }
  }
  return axis;
}

// Signed volume (p1-p0) . ((p2-p0) x (p3-p0)) (6 times the tet volume).
double TetVolume6(const double* p0, const double* p1, const double* p2, const double* p3)
{
  const double a[3] = { p1[0] - p0[0], p1[1] - p0[1], p1[2] - p0[2] };
  const double b[3] = { p2[0] - p0[0], p2[1] - p0[1], p2[2] - p0[2] };
  const double c[3] = { p3[0] - p0[0], p3[1] - p0[1], p3[2] - p0[2] };
  return a[0] * (b[1] * c[2] - b[2] * c[1]) - a[1] * (b[0] * c[2] - b[2] * c[0]) +
    a[2] * (b[0] * c[1] - b[1] * c[0]);
}
// The piece a request asks for, or the whole data set (piece 0 of 1) when the request
// is out of range.
void RequestedPiece(vtkInformation* outInfo, int& piece, int& numPieces)
{
  piece = 0;
  numPieces = 1;
  if (outInfo->Has(vtkStreamingDemandDrivenPipeline::UPDATE_PIECE_NUMBER()))
  {
    piece = outInfo->Get(vtkStreamingDemandDrivenPipeline::UPDATE_PIECE_NUMBER());
  }
  if (outInfo->Has(vtkStreamingDemandDrivenPipeline::UPDATE_NUMBER_OF_PIECES()))
  {
    numPieces = outInfo->Get(vtkStreamingDemandDrivenPipeline::UPDATE_NUMBER_OF_PIECES());
  }
  if (numPieces < 1 || piece < 0 || piece >= numPieces)
  {
    piece = 0;
    numPieces = 1;
  }
}

// The kinds made of whole vtkStructuredGrid blocks: the blocks' names and the maker of
// block b.
struct BlockSet
{
  std::vector<std::string> Names;
  std::function<vtkSmartPointer<vtkStructuredGrid>(int)> Make;
};

// Curvilinear Multiblock: the warped lattice cut into divisions[a] blocks along axis a
// (clamped to [1, cells[a]]). map and model must outlive the set.
BlockSet CurvilinearBlocks(const int divisions[3], const int numCells[3], const LatticeMap& map,
  const DensityModel& model)
{
  BlockSet set;
  std::array<int, 3> divs;
  const std::array<int, 3> cells = { numCells[0], numCells[1], numCells[2] };
  for (int a = 0; a < 3; ++a)
  {
    divs[a] = divisions[a] < 1 ? 1 : divisions[a] > cells[a] ? cells[a] : divisions[a];
  }
  const int numBlocks = divs[0] * divs[1] * divs[2];
  for (int b = 0; b < numBlocks; ++b)
  {
    set.Names.push_back("Block " + std::to_string(b));
  }
  set.Make = [&map, &model, divs, cells](int b) {
    const int bidx[3] = { b % divs[0], (b / divs[0]) % divs[1], b / (divs[0] * divs[1]) };
    PointRange r;
    for (int a = 0; a < 3; ++a)
    {
      // Block bidx covers cells [bidx*n/D, (bidx+1)*n/D): points one more.
      r.Lo[a] = static_cast<int>(static_cast<std::int64_t>(cells[a]) * bidx[a] / divs[a]);
      r.Hi[a] = static_cast<int>(static_cast<std::int64_t>(cells[a]) * (bidx[a] + 1) / divs[a]);
    }
    return MakeStructuredBlock(map, r, model);
  };
  return set;
}

// Yin-Yang Shell: the two patches of the shell between radii[0] and radii[1] around
// center, each with dims points. model must outlive the set.
BlockSet YinYangBlocks(
  const double center[3], const int dims[3], const double radii[2], const DensityModel& model)
{
  BlockSet set;
  set.Names = { "Yin", "Yang" };
  ShellPatchMap shellMap;
  for (int a = 0; a < 3; ++a)
  {
    shellMap.Center[a] = center[a];
    shellMap.Dims[a] = dims[a];
  }
  shellMap.Radii[0] = radii[0];
  shellMap.Radii[1] = radii[1];
  const PointRange full = FullRange(dims);
  set.Make = [&model, shellMap, full](int b) {
    ShellPatchMap patch = shellMap;
    patch.Yang = b == 1;
    return MakeStructuredBlock(patch, full, model);
  };
  return set;
}

// Overset boxes: block 0 the fine box (its own warped lattice over fineBounds), block 1
// the coarse box (map, the lattice over Bounds); blanked adds the PLOT3D-style hole of
// the coarse box. map and model must outlive the set.
BlockSet OversetBlocks(const double fineBounds[6], const int dims[3], double warpAmplitude,
  const LatticeMap& map, const int cells[3], bool blanked, const DensityModel& model)
{
  BlockSet set;
  set.Names = { "Fine Box", "Coarse Box" };
  const LatticeMap fineMap = MakeLatticeMap(fineBounds, dims, warpAmplitude);
  std::array<double, 6> hole;
  for (int a = 0; a < 3; ++a)
  {
    // FineBoxBounds shrunk by 1.5 coarse spacings h = (max - min) / (n - 1).
    const double h = map.Len[a] / cells[a];
    hole[2 * a] = fineBounds[2 * a] + kHoleInsetSpacings * h;
    hole[2 * a + 1] = fineBounds[2 * a + 1] - kHoleInsetSpacings * h;
  }
  const PointRange full = FullRange(dims);
  set.Make = [&map, &model, fineMap, hole, full, blanked](int b) {
    vtkSmartPointer<vtkStructuredGrid> grid =
      MakeStructuredBlock(b == 0 ? fineMap : map, full, model);
    if (blanked)
    {
      AddBlanking(grid, b == 0 ? nullptr : hole.data());
    }
    return grid;
  };
  return set;
}

// Names every block of set on output and makes this piece's share of them (the others
// stay null: same structure and names on every piece), reporting progress on algorithm.
void WriteBlocks(vtkMultiBlockDataSet* output, const BlockSet& set, int piece, int numPieces,
  vtkAlgorithm* algorithm)
{
  const int numBlocks = static_cast<int>(set.Names.size());
  output->SetNumberOfBlocks(static_cast<unsigned int>(numBlocks));
  vtkIdType firstBlock, endBlock;
  PieceShare(numBlocks, piece, numPieces, firstBlock, endBlock);
  for (int b = 0; b < numBlocks; ++b)
  {
    output->GetMetaData(static_cast<unsigned int>(b))
      ->Set(vtkCompositeDataSet::NAME(), set.Names[b].c_str());
    if (b < firstBlock || b >= endBlock)
    {
      continue; // another piece's block
    }
    output->SetBlock(static_cast<unsigned int>(b), set.Make(b));
    algorithm->UpdateProgress(static_cast<double>(b + 1 - firstBlock) / (endBlock - firstBlock));
  }
}

// Image Data: the points of range r of the unwarped lattice (map) with "Density";
// an empty image when empty.
vtkSmartPointer<vtkImageData> MakeImageBlock(const LatticeMap& map, const PointRange& r,
  const int cells[3], const DensityModel& model, bool empty)
{
  auto image = vtkSmartPointer<vtkImageData>::New();
  if (empty)
  {
    return image;
  }
  double spacing[3];
  for (int a = 0; a < 3; ++a)
  {
    spacing[a] = map.Len[a] / cells[a];
  }
  image->SetOrigin(map.Lo[0], map.Lo[1], map.Lo[2]);
  image->SetSpacing(spacing);
  image->SetExtent(r.Lo[0], r.Hi[0], r.Lo[1], r.Hi[1], r.Lo[2], r.Hi[2]);
  // Density at the positions vtkImageData reports: origin + index * spacing.
  const vtkIdType n = r.NumberOfPoints();
  const vtkIdType ni = r.Size(0);
  const vtkIdType nij = ni * r.Size(1);
  auto density = vtkSmartPointer<vtkDoubleArray>::New();
  density->SetName("Density");
  density->SetNumberOfTuples(n);
  double* rho = density->GetPointer(0);
  vtkSMPTools::For(0, n, [&](vtkIdType begin, vtkIdType end) {
    for (vtkIdType id = begin; id < end; ++id)
    {
      const vtkIdType idx[3] = { r.Lo[0] + id % ni, r.Lo[1] + (id % nij) / ni,
        r.Lo[2] + id / nij };
      const double x[3] = { map.Lo[0] + idx[0] * spacing[0], map.Lo[1] + idx[1] * spacing[1],
        map.Lo[2] + idx[2] * spacing[2] };
      rho[id] = model(x);
    }
  });
  image->GetPointData()->SetScalars(density);
  return image;
}

// The Kuhn subdivision of the hexahedra of range r (points xyz, i fastest) into six
// positively oriented tetrahedra each.
vtkSmartPointer<vtkCellArray> KuhnTetrahedra(const PointRange& r, const double* xyz)
{
  const vtkIdType ni = r.Size(0);
  const vtkIdType nj = r.Size(1);
  const vtkIdType hi = ni - 1;
  const vtkIdType hj = nj - 1;
  const vtkIdType hk = r.Size(2) - 1;
  const vtkIdType numHex = hi * hj * hk;
  // One tetrahedron per ordering (a, b, c) of the axes, vertices v, v+e_a, v+e_a+e_b,
  // v+(1,1,1). Corner bit 1 = +x, 2 = +y, 4 = +z.
  static const int kPerm[6][3] = { { 0, 1, 2 }, { 0, 2, 1 }, { 1, 0, 2 }, { 1, 2, 0 },
    { 2, 0, 1 }, { 2, 1, 0 } };
  vtkNew<vtkIdTypeArray> connectivity;
  connectivity->SetNumberOfTuples(numHex * 24);
  vtkIdType* conn = connectivity->GetPointer(0);
  vtkSMPTools::For(0, numHex, [&](vtkIdType begin, vtkIdType end) {
    for (vtkIdType h = begin; h < end; ++h)
    {
      const vtkIdType i = h % hi;
      const vtkIdType j = (h / hi) % hj;
      const vtkIdType k = h / (hi * hj);
      vtkIdType corner[8];
      for (int c = 0; c < 8; ++c)
      {
        corner[c] = (i + (c & 1)) + ni * ((j + ((c >> 1) & 1)) + nj * (k + ((c >> 2) & 1)));
      }
      vtkIdType* t = conn + 24 * h;
      for (int p = 0; p < 6; ++p, t += 4)
      {
        const int b0 = 1 << kPerm[p][0];
        const int b1 = b0 | (1 << kPerm[p][1]);
        t[0] = corner[0];
        t[1] = corner[b0];
        t[2] = corner[b1];
        t[3] = corner[7];
        if (TetVolume6(xyz + 3 * t[0], xyz + 3 * t[1], xyz + 3 * t[2], xyz + 3 * t[3]) < 0.0)
        {
          std::swap(t[1], t[2]);
        }
      }
    }
  });
  auto tets = vtkSmartPointer<vtkCellArray>::New();
  tets->SetData(4, connectivity);
  return tets;
}

// Planar Triangles: every quad (i, j) of the planar lattice range r (points xyz, i
// fastest, one point along z) split along its diagonal (i, j)-(i+1, j+1) into two
// triangles, counter-clockwise seen from +z.
vtkSmartPointer<vtkCellArray> PlanarTriangles(const PointRange& r)
{
  const vtkIdType ni = r.Size(0);
  const vtkIdType numQuads = (ni - 1) * (r.Size(1) - 1);
  vtkNew<vtkIdTypeArray> connectivity;
  connectivity->SetNumberOfTuples(numQuads * 6);
  vtkIdType* conn = connectivity->GetPointer(0);
  for (vtkIdType q = 0; q < numQuads; ++q)
  {
    const vtkIdType v = q % (ni - 1) + ni * (q / (ni - 1));
    const vtkIdType t[6] = { v, v + 1, v + ni + 1, v, v + ni + 1, v + ni };
    std::copy(t, t + 6, conn + 6 * q);
  }
  auto triangles = vtkSmartPointer<vtkCellArray>::New();
  triangles->SetData(3, connectivity);
  return triangles;
}

// Unstructured Tetrahedra: the points of range r of the warped lattice (map) with
// "Density", Kuhn-subdivided; no cells (and no points) when empty.
vtkSmartPointer<vtkUnstructuredGrid> MakeTetrahedraBlock(
  const LatticeMap& map, const PointRange& r, const DensityModel& model, bool empty)
{
  auto ugrid = vtkSmartPointer<vtkUnstructuredGrid>::New();
  if (empty)
  {
    vtkNew<vtkPoints> points;
    points->SetDataTypeToDouble();
    ugrid->SetPoints(points);
    return ugrid;
  }
  vtkSmartPointer<vtkPoints> points = MakeLatticePoints(map, r);
  const double* xyz = vtkDoubleArray::SafeDownCast(points->GetData())->GetPointer(0);
  ugrid->SetPoints(points);
  ugrid->GetPointData()->SetScalars(MakeDensity(model, r.NumberOfPoints(), xyz));
  ugrid->SetCells(VTK_TETRA, KuhnTetrahedra(r, xyz));
  return ugrid;
}
// This piece's slab of the planar kinds: the unwarped lattice of dimensions[0] x
// dimensions[1] points over bounds in z = 0, as quads (a structured grid of one point
// along z) or split into triangles; an empty grid for a piece without cells.
vtkSmartPointer<vtkDataSet> PlanarBlock(const double bounds[6], const int dimensions[3],
  bool triangulated, int piece, int numPieces, const DensityModel& model)
{
  const double plane[6] = { bounds[0], bounds[1], bounds[2], bounds[3], 0.0, 0.0 };
  const int dims[3] = { dimensions[0], dimensions[1], 1 };
  const int lattice[3] = { dims[0], dims[1], 2 };
  const LatticeMap flat = MakeLatticeMap(plane, lattice, 0.0);
  const int slab = SlabAxis(dims);
  vtkIdType cellBegin, cellEnd;
  PieceShare(dims[slab] - 1, piece, numPieces, cellBegin, cellEnd);
  PointRange r = FullRange(dims);
  r.Lo[slab] = static_cast<int>(cellBegin);
  r.Hi[slab] = static_cast<int>(cellEnd);
  if (cellEnd <= cellBegin)
    return vtkSmartPointer<vtkUnstructuredGrid>::New();
  vtkSmartPointer<vtkStructuredGrid> quads = MakeStructuredBlock(flat, r, model);
  if (!triangulated)
    return quads;
  auto triangles = vtkSmartPointer<vtkUnstructuredGrid>::New();
  triangles->SetPoints(quads->GetPoints());
  triangles->GetPointData()->ShallowCopy(quads->GetPointData());
  triangles->SetCells(VTK_TRIANGLE, PlanarTriangles(r));
  return triangles;
}

} // namespace

//------------------------------------------------------------------------------
vtkFlowImagingPhantom::vtkFlowImagingPhantom()
{
  this->SetNumberOfInputPorts(0);
}

//------------------------------------------------------------------------------
vtkFlowImagingPhantom::~vtkFlowImagingPhantom() = default;

//------------------------------------------------------------------------------
double vtkFlowImagingPhantom::EvaluateDensity(const double x[3]) const
{
  return MakeDensityModel(this->ObjectType, this->Amplitude, this->BackgroundDensity,
    this->Center, this->Width, this->Widths, this->ShellRadii, this->MachNumber,
    this->SpecificHeatRatio, this->FlowDirection)(x);
}

//------------------------------------------------------------------------------
void vtkFlowImagingPhantom::EvaluateLatticePoint(int i, int j, int k, double x[3]) const
{
  MakeLatticeMap(this->Bounds, this->Dimensions, this->WarpAmplitude).Point(i, j, k, x);
}

//------------------------------------------------------------------------------
bool vtkFlowImagingPhantom::CheckParameters()
{
  return this->CheckLattice() && this->CheckFineBox() && this->CheckObject() &&
    this->CheckHypersonicSphere();
}

//------------------------------------------------------------------------------
bool vtkFlowImagingPhantom::CheckLattice()
{
  const char* axes = "xyz";
  double numPoints = 1.0;
  const bool planar = this->GridType == PLANAR_QUADS || this->GridType == PLANAR_TRIANGLES ||
    this->GridType == AXISYMMETRIC_QUADS || this->GridType == AXISYMMETRIC_TRIANGLES;
  const bool meridian =
    this->GridType == AXISYMMETRIC_QUADS || this->GridType == AXISYMMETRIC_TRIANGLES;
  if (meridian && !(this->Bounds[3] > std::max(this->Bounds[2], 0.0)))
  {
    vtkErrorMacro("Bounds[3] (" << this->Bounds[3] << ") must exceed max(Bounds[2], 0): the "
                  "axisymmetric grids cover r = y in [max(Bounds[2], 0), Bounds[3]].");
    return false;
  }
  for (int a = 0; a < (planar ? 2 : 3); ++a)
  {
    if (this->Dimensions[a] < 2)
    {
      vtkErrorMacro("Dimensions[" << a << "] (points along " << axes[a] << ") is "
                                  << this->Dimensions[a] << "; it must be at least 2.");
      return false;
    }
    numPoints *= this->Dimensions[a];
    if (this->GridType == YIN_YANG_SHELL)
    {
      continue; // Bounds are not used
    }
    if (!(this->Bounds[2 * a + 1] > this->Bounds[2 * a]) ||
      !std::isfinite(this->Bounds[2 * a + 1] - this->Bounds[2 * a]))
    {
      vtkErrorMacro("Bounds along " << axes[a] << " are [" << this->Bounds[2 * a] << ", "
                                    << this->Bounds[2 * a + 1]
                                    << "]; the maximum must be greater than the minimum.");
      return false;
    }
  }
  if (numPoints > 2147483648.0)
  {
    vtkErrorMacro("Dimensions " << this->Dimensions[0] << " x " << this->Dimensions[1] << " x "
                                << this->Dimensions[2] << " give " << numPoints
                                << " points; at most 2^31 = 2147483648 are allowed.");
    return false;
  }
  return true;
}

//------------------------------------------------------------------------------
bool vtkFlowImagingPhantom::CheckFineBox()
{
  if (!(this->GridType == OVERSET_BOXES || this->GridType == OVERSET_BOXES_BLANKED))
  {
    return true;
  }
  const char* axes = "xyz";
  const double* f = this->FineBoxBounds;
  const double* b = this->Bounds;
  for (int a = 0; a < 3; ++a)
  {
    if (!(f[2 * a + 1] > f[2 * a]) || !std::isfinite(f[2 * a + 1] - f[2 * a]))
    {
      vtkErrorMacro("FineBoxBounds along " << axes[a] << " are [" << f[2 * a] << ", "
                                           << f[2 * a + 1]
                                           << "]; the maximum must be greater than the "
                                              "minimum.");
      return false;
    }
    if (!(b[2 * a] < f[2 * a] && f[2 * a + 1] < b[2 * a + 1]))
    {
      vtkErrorMacro("FineBoxBounds along " << axes[a] << " are [" << f[2 * a] << ", "
                                           << f[2 * a + 1]
                                           << "]; the fine box must lie strictly inside "
                                              "Bounds ["
                                           << b[2 * a] << ", " << b[2 * a + 1] << "].");
      return false;
    }
  }
  return true;
}

//------------------------------------------------------------------------------
bool vtkFlowImagingPhantom::CheckObject()
{
  if (this->ObjectType == SPHERICAL_SHELL || this->GridType == YIN_YANG_SHELL)
  {
    const double ri = this->ShellRadii[0];
    const double ro = this->ShellRadii[1];
    // The shell formula divides by (r_o^2 - r_i^2)^2: it must be finite and non-zero too.
    const double span = ro * ro - ri * ri;
    if (!(ri >= 0.0) || !(ro > ri) || !std::isfinite(ro) || !(span > 0.0) ||
      !std::isfinite(span * span) || !(span * span > 0.0))
    {
      vtkErrorMacro("ShellRadii are (" << ri << ", " << ro
                                       << "); they must be finite with 0 <= inner radius < "
                                          "outer radius (and r_o^2 - r_i^2 a finite, non-zero "
                                          "double).");
      return false;
    }
  }
  if (this->ObjectType == ANISOTROPIC_GAUSSIAN)
  {
    for (int a = 0; a < 3; ++a)
    {
      if (!(this->Widths[a] > 0.0))
      {
        vtkErrorMacro("Widths[" << a << "] is " << this->Widths[a]
                                << "; the anisotropic Gaussian widths must be > 0.");
        return false;
      }
    }
  }
  else if (this->ObjectType != SPHERICAL_SHELL && !(this->Width > 0.0))
  {
    vtkErrorMacro("Width is " << this->Width << "; it must be > 0 (Gaussian sigma, sphere "
                                                "or lens radius, gradient length).");
    return false;
  }
  if (this->ObjectType == LINEAR_GRADIENT)
  {
    const double* f = this->FlowDirection;
    const double norm = std::sqrt(f[0] * f[0] + f[1] * f[1] + f[2] * f[2]);
    if (!(norm > 0.0) || !std::isfinite(norm))
    {
      vtkErrorMacro("FlowDirection is (" << f[0] << ", " << f[1] << ", " << f[2]
                                         << "); the Linear Gradient's direction must be a "
                                            "non-zero, finite vector.");
      return false;
    }
  }
  return true;
}

//------------------------------------------------------------------------------
bool vtkFlowImagingPhantom::CheckHypersonicSphere()
{
  if (this->ObjectType != HYPERSONIC_SPHERE)
  {
    return true;
  }
  if (!(this->MachNumber > 1.0) || !std::isfinite(this->MachNumber))
  {
    vtkErrorMacro("MachNumber is " << this->MachNumber
                                   << "; the Hypersonic Sphere needs a finite M > 1.");
    return false;
  }
  if (!(this->SpecificHeatRatio > 1.0 && this->SpecificHeatRatio <= 5.0 / 3.0 + 1e-6))
  {
    vtkErrorMacro("SpecificHeatRatio is " << this->SpecificHeatRatio
                                          << "; it must be in (1, 5/3].");
    return false;
  }
  const double* f = this->FlowDirection;
  const double norm = std::sqrt(f[0] * f[0] + f[1] * f[1] + f[2] * f[2]);
  if (!(norm > 0.0) || !std::isfinite(norm))
  {
    vtkErrorMacro("FlowDirection is (" << f[0] << ", " << f[1] << ", " << f[2]
                                       << "); it must be a non-zero, finite vector.");
    return false;
  }
  if (!(this->BackgroundDensity > 0.0))
  {
    vtkErrorMacro("BackgroundDensity (the free-stream density of the Hypersonic Sphere) is "
      << this->BackgroundDensity << "; it must be > 0.");
    return false;
  }
  BowShock shock;
  shock.Init(this->Width, this->MachNumber, this->SpecificHeatRatio, f);
  if (!shock.Valid)
  {
    vtkErrorMacro("MachNumber " << this->MachNumber
                                << " is too close to 1: Billig's shock radius of curvature "
                                   "1.143 R exp(0.54 / (M - 1)^1.2) overflows.");
    return false;
  }
  return true;
}

//------------------------------------------------------------------------------
int vtkFlowImagingPhantom::RequestInformation(
  vtkInformation*, vtkInformationVector**, vtkInformationVector* outputVector)
{
  // Each piece produces its own share of the cells (see the class description).
  vtkInformation* outInfo = outputVector->GetInformationObject(0);
  outInfo->Set(vtkAlgorithm::CAN_HANDLE_PIECE_REQUEST(), 1);
  return 1;
}

//------------------------------------------------------------------------------
int vtkFlowImagingPhantom::RequestData(
  vtkInformation*, vtkInformationVector**, vtkInformationVector* outputVector)
{
  vtkInformation* outInfo = outputVector->GetInformationObject(0);
  vtkMultiBlockDataSet* output = vtkMultiBlockDataSet::GetData(outInfo);
  if (!output)
  {
    vtkErrorMacro("No vtkMultiBlockDataSet output.");
    return 0;
  }
  output->Initialize();
  if (!this->CheckParameters())
  {
    return 0;
  }
  int piece, numPieces;
  RequestedPiece(outInfo, piece, numPieces);

  const bool meridian =
    this->GridType == AXISYMMETRIC_QUADS || this->GridType == AXISYMMETRIC_TRIANGLES;
  const bool planar =
    this->GridType == PLANAR_QUADS || this->GridType == PLANAR_TRIANGLES || meridian;
  if (this->GridType != IMAGE_DATA && this->GridType != YIN_YANG_SHELL && !planar &&
    this->WarpAmplitude > 0.3)
  {
    vtkWarningMacro("WarpAmplitude " << this->WarpAmplitude
                                     << " > 0.3: the warp folds at about 0.318, "
                                        "some cells may be inverted.");
  }

  const DensityModel model = MakeDensityModel(this->ObjectType, this->Amplitude,
    this->BackgroundDensity, this->Center, this->Width, this->Widths, this->ShellRadii,
    this->MachNumber, this->SpecificHeatRatio, this->FlowDirection);
  const LatticeMap map = MakeLatticeMap(this->Bounds, this->Dimensions, this->WarpAmplitude);

  const int cells[3] = { this->Dimensions[0] - 1, this->Dimensions[1] - 1,
    this->Dimensions[2] - 1 };

  // The kinds made of whole vtkStructuredGrid blocks: each piece makes its
  // share of the blocks, the others are null (same structure and names on
  // every piece).
  if (this->GridType == CURVILINEAR_MULTIBLOCK)
  {
    WriteBlocks(output, CurvilinearBlocks(this->BlockDivisions, cells, map, model), piece,
      numPieces, this);
    return 1;
  }
  if (this->GridType == YIN_YANG_SHELL)
  {
    WriteBlocks(output, YinYangBlocks(this->Center, this->Dimensions, this->ShellRadii, model),
      piece, numPieces, this);
    return 1;
  }
  if (this->GridType == OVERSET_BOXES || this->GridType == OVERSET_BOXES_BLANKED)
  {
    WriteBlocks(output,
      OversetBlocks(this->FineBoxBounds, this->Dimensions, this->WarpAmplitude, map, cells,
        this->GridType == OVERSET_BOXES_BLANKED, model),
      piece, numPieces, this);
    return 1;
  }

  // Image Data, Unstructured Tetrahedra and the planar kinds: one block, cut into slabs
  // of cells along the axis with the most cells when there are several pieces.
  output->SetNumberOfBlocks(1);
  output->GetMetaData(0u)->Set(vtkCompositeDataSet::NAME(), "Block 0");
  if (planar)
  {
    // The axisymmetric kinds: the planar lattice over the half-plane r = y >= 0.
    double bounds[6] = { this->Bounds[0], this->Bounds[1], this->Bounds[2], this->Bounds[3],
      this->Bounds[4], this->Bounds[5] };
    if (meridian)
      bounds[2] = std::max(bounds[2], 0.0);
    output->SetBlock(0, PlanarBlock(bounds, this->Dimensions,
                          this->GridType == PLANAR_TRIANGLES ||
                            this->GridType == AXISYMMETRIC_TRIANGLES,
                          piece, numPieces, model));
    return 1;
  }
  const int slab = SlabAxis(this->Dimensions);
  vtkIdType cellBegin, cellEnd;
  PieceShare(cells[slab], piece, numPieces, cellBegin, cellEnd);
  const bool empty = cellEnd <= cellBegin;
  PointRange r = FullRange(this->Dimensions);
  r.Lo[slab] = static_cast<int>(cellBegin);
  r.Hi[slab] = static_cast<int>(cellEnd);

  if (this->GridType == IMAGE_DATA)
  {
    output->SetBlock(0, MakeImageBlock(map, r, cells, model, empty));
  }
  else
  {
    output->SetBlock(0, MakeTetrahedraBlock(map, r, model, empty));
  }
  return 1;
}

//------------------------------------------------------------------------------
void vtkFlowImagingPhantom::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  static const char* objectNames[] = { "Gaussian", "Anisotropic Gaussian", "Uniform Sphere",
    "Hypersonic Sphere", "Spherical Shell", "Luneburg Lens", "Linear Gradient" };
  static const char* gridNames[] = { "Image Data", "Curvilinear Multiblock",
    "Unstructured Tetrahedra", "Overset Boxes", "Overset Boxes (Blanked)", "Yin-Yang Shell",
    "Planar Quads", "Planar Triangles", "Axisymmetric Quads", "Axisymmetric Triangles" };
  os << indent << "ObjectType: " << this->ObjectType << " ("
     << objectNames[this->ObjectType < GAUSSIAN || this->ObjectType > LINEAR_GRADIENT
           ? 0
           : this->ObjectType]
     << ")\n";
  os << indent << "GridType: " << this->GridType << " ("
     << gridNames[this->GridType < IMAGE_DATA || this->GridType > AXISYMMETRIC_TRIANGLES ? 0
                                                                                   : this->GridType]
     << ")\n";
  os << indent << "Bounds: (" << this->Bounds[0] << ", " << this->Bounds[1] << ", "
     << this->Bounds[2] << ", " << this->Bounds[3] << ", " << this->Bounds[4] << ", "
     << this->Bounds[5] << ")\n";
  os << indent << "FineBoxBounds: (" << this->FineBoxBounds[0] << ", " << this->FineBoxBounds[1]
     << ", " << this->FineBoxBounds[2] << ", " << this->FineBoxBounds[3] << ", "
     << this->FineBoxBounds[4] << ", " << this->FineBoxBounds[5] << ")\n";
  os << indent << "Dimensions: (" << this->Dimensions[0] << ", " << this->Dimensions[1] << ", "
     << this->Dimensions[2] << ")\n";
  os << indent << "BlockDivisions: (" << this->BlockDivisions[0] << ", "
     << this->BlockDivisions[1] << ", " << this->BlockDivisions[2] << ")\n";
  os << indent << "WarpAmplitude: " << this->WarpAmplitude << "\n";
  os << indent << "Amplitude: " << this->Amplitude << "\n";
  os << indent << "BackgroundDensity: " << this->BackgroundDensity << "\n";
  os << indent << "Center: (" << this->Center[0] << ", " << this->Center[1] << ", "
     << this->Center[2] << ")\n";
  os << indent << "Width: " << this->Width << "\n";
  os << indent << "Widths: (" << this->Widths[0] << ", " << this->Widths[1] << ", "
     << this->Widths[2] << ")\n";
  os << indent << "ShellRadii: (" << this->ShellRadii[0] << ", " << this->ShellRadii[1]
     << ")\n";
  os << indent << "MachNumber: " << this->MachNumber << "\n";
  os << indent << "SpecificHeatRatio: " << this->SpecificHeatRatio << "\n";
  os << indent << "FlowDirection: (" << this->FlowDirection[0] << ", " << this->FlowDirection[1]
     << ", " << this->FlowDirection[2] << ")\n";
}
