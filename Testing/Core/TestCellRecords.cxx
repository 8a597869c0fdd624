// CellRecords: cells sent as records decode to the cells they came from, and integrate
// as those cells do, bit for bit (region partitioning's exchange between ranks depends on
// both).
#include "CellRecords.h"
#include "CoreTestSupport.h"
#include "ImagePlane.h"
#include "RayIntegration.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <string>
#include <vector>

using flowimaging::CellKind;
using flowimaging::DecodedCells;
using flowimaging::ImagePlane;
using flowimaging::Mesh;
using flowimaging::RayIntegrator;
using flowimaging_test::Box;

namespace
{
ImagePlane ObliquePlane(int pixels)
{
  ImagePlane plane;
  std::string error;
  const double d[3] = { 0.3, -0.2, -1.0 }, up[3] = { 0, 1, 0 }, c[3] = { 0.5, 0.5, 0.5 };
  EXPECT_TRUE(plane.SetView(d, up, c, &error)) << error;
  EXPECT_TRUE(plane.SetImage(2.0, 2.0, pixels, pixels, &error)) << error;
  return plane;
}

// The mesh of decoded cells (point or cell values), as the region partition builds it.
Mesh DecodedMesh(const DecodedCells& cells, bool onPoints, int nq)
{
  Mesh m;
  m.Points = cells.Points.data();
  m.NumberOfPoints = std::int64_t(cells.Points.size() / 3);
  m.Offsets = cells.Offsets.data();
  m.Connectivity = cells.Connectivity.data();
  m.Kinds = cells.Kinds.data();
  m.NumberOfCells = std::int64_t(cells.Kinds.size());
  m.NumberOfQuantities = nq;
  (onPoints ? m.PointValues : m.CellValues) = cells.Values.data();
  m.CellBlocks = cells.CellBlocks.data();
  m.CellDiagonals = cells.Diagonals.data();
  return m;
}

// Every cell of `meshes` to records and back: the same kind, block, diagonals, points and
// values; and the decoded cells' image equals the originals' bit for bit.
void ExpectRoundTrip(const ImagePlane& plane, const std::vector<Mesh>& meshes, bool onPoints, int nq)
{
  RayIntegrator original(plane, meshes, nq);
  std::vector<double> records;
  for (std::int64_t g = 0; g < original.GetNumberOfCells(); ++g)
    flowimaging::AppendCellRecord(original, g, onPoints, nq, records);
  DecodedCells cells;
  ASSERT_EQ(flowimaging::DecodeCellRecords(records, onPoints, nq, cells),
    std::size_t(original.GetNumberOfCells()));
  const std::vector<Mesh> decoded = { DecodedMesh(cells, onPoints, nq) };
  RayIntegrator copy(plane, decoded, nq);
  for (std::int64_t g = 0; g < original.GetNumberOfCells(); ++g)
  {
    CellKind k0, k1;
    const double *p0[8], *v0[8], *p1[8], *v1[8];
    const int n0 = original.GetCell(g, k0, p0, v0), n1 = copy.GetCell(g, k1, p1, v1);
    ASSERT_EQ(n0, n1) << g;
    EXPECT_EQ(k0, k1) << g;
    EXPECT_EQ(original.GetBlock(g), copy.GetBlock(g)) << g;
    EXPECT_EQ(original.GetDiagonals(g), copy.GetDiagonals(g)) << g;
    for (int v = 0; v < n0; ++v)
    {
      EXPECT_EQ(std::memcmp(p0[v], p1[v], 3 * sizeof(double)), 0) << g;
      EXPECT_EQ(std::memcmp(v0[v], v1[v], std::size_t(nq) * sizeof(double)), 0) << g;
    }
  }
  const std::vector<double> a = flowimaging_test::Integrate(plane, meshes, nq);
  const std::vector<double> b = flowimaging_test::Integrate(plane, decoded, nq);
  ASSERT_EQ(a.size(), b.size());
  int hits = 0;
  for (std::size_t i = 0; i < a.size(); ++i)
  {
    hits += a[i] != 0.0;
    EXPECT_EQ(std::memcmp(&a[i], &b[i], sizeof(double)), 0) << i << " " << a[i] << " " << b[i];
  }
  EXPECT_GT(hits, int(a.size() / 4));
}
} // namespace

TEST(CellRecords, PointDataCellsRoundTripAndIntegrateAlike)
{
  const ImagePlane plane = ObliquePlane(48);
  const int n[3] = { 6, 5, 4 };
  const std::vector<double> view =
    flowimaging_test::ToView(plane, flowimaging_test::WarpedLattice(n, Box{ { 0, 0, 0 }, { 1, 1, 1 } }, 0.1));
  const int nq = 2;
  std::vector<double> values;
  for (std::size_t p = 0; p < view.size() / 3; ++p)
  {
    values.push_back(std::sin(3.0 * view[3 * p]) + view[3 * p + 2]);
    values.push_back(0.5 - view[3 * p + 1]);
  }
  Mesh structured = flowimaging_test::Structured(n, view, values, nq);
  structured.Block = 7;
  // Explicit cells of every kind over the lattice's points, in another block, with quad
  // diagonals given per cell (bit q: quad q split from its second vertex).
  flowimaging_test::ExplicitCells explicitCells;
  explicitCells.Add(CellKind::Tetra, { 0, 1, 6, 30 });
  explicitCells.Add(CellKind::Pyramid, { 1, 2, 8, 7, 37 });
  explicitCells.Add(CellKind::Wedge, { 2, 3, 8, 32, 33, 38 });
  explicitCells.Add(CellKind::Hexahedron, { 3, 4, 10, 9, 33, 34, 40, 39 });
  explicitCells.Add(CellKind::Voxel, { 4, 5, 10, 11, 34, 35, 40, 41 });
  Mesh other = explicitCells.Make(view, values, nq);
  other.Block = 2;
  const std::vector<std::uint8_t> diagonals = { 0, 1, 5, 0x2a, 0x15 };
  other.CellDiagonals = diagonals.data();
  ExpectRoundTrip(plane, { structured, other }, true, nq);
}

TEST(CellRecords, CellDataCellsRoundTripAndIntegrateAlike)
{
  const ImagePlane plane = ObliquePlane(40);
  const int n[3] = { 5, 5, 5 };
  const std::vector<double> view =
    flowimaging_test::ToView(plane, flowimaging_test::WarpedLattice(n, Box{ { 0, 0, 0 }, { 1, 1, 1 } }, 0.05));
  flowimaging_test::ExplicitCells cells;
  for (int c = 0; c < 4 * 4 * 4; ++c)
  {
    std::int64_t ids[8];
    flowimaging::StructuredHexPoints(n, c, ids);
    cells.Add(CellKind::Hexahedron, { ids[0], ids[1], ids[2], ids[3], ids[4], ids[5], ids[6], ids[7] });
  }
  const int nq = 3;
  std::vector<double> cellValues;
  for (int c = 0; c < 64; ++c)
    for (int q = 0; q < nq; ++q)
      cellValues.push_back(0.25 * q + std::cos(0.7 * c));
  const std::vector<double> noPointValues;
  Mesh m = cells.Make(view, noPointValues, nq);
  m.PointValues = nullptr;
  m.CellValues = cellValues.data();
  std::vector<std::int64_t> blocks;
  for (int c = 0; c < 64; ++c)
    blocks.push_back(c % 3);
  m.CellBlocks = blocks.data();
  ExpectRoundTrip(plane, { m }, false, nq);
}

TEST(CellRecords, MalformedTailEndsTheDecoding)
{
  // One good tetra record, then a record claiming 9 vertices, then one running past the end.
  std::vector<double> records = { 10, 4, 3, -1 };
  for (int k = 0; k < 12; ++k)
    records.push_back(0.1 * k);
  records.insert(records.end(), { 1.0, 2.0, 3.0, 4.0 });
  const std::size_t good = records.size();
  DecodedCells cells;
  ASSERT_EQ(flowimaging::DecodeCellRecords(records, true, 1, cells), 1u);
  EXPECT_EQ(cells.CellBlocks, std::vector<std::int64_t>{ 3 });
  EXPECT_EQ(cells.Diagonals, std::vector<std::uint8_t>{ flowimaging::kViewDiagonals });
  EXPECT_EQ(cells.Values, (std::vector<double>{ 1.0, 2.0, 3.0, 4.0 }));
  records.insert(records.end(), { 12, 9, 0, 0 });
  EXPECT_EQ(flowimaging::DecodeCellRecords(records, true, 1, cells), 1u);
  records.resize(good);
  records.insert(records.end(), { 10, 4, 0, 0, 1.0 });
  EXPECT_EQ(flowimaging::DecodeCellRecords(records, true, 1, cells), 1u);
}
