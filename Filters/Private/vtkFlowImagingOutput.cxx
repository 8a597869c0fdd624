#include "vtkFlowImagingOutput.h"

#include "DisplayRange.h"
#include "vtkFlowImagingParallel.h"
#include "vtkFlowImagingStrategy.h" // ThreadedFor

#include <vtkDoubleArray.h>
#include <vtkFieldData.h>
#include <vtkImageData.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkStringArray.h>

#include <array>
#include <limits>

namespace flowimaging_vtk
{

OutputImage::OutputImage(vtkImageData* output, int nx, int ny, int k, bool holdsImage)
  : Output(output)
  , Nx(nx)
  , Ny(ny)
  , K(k)
  , HoldsImage(holdsImage)
{
}

void OutputImage::SetGeometry(double width, double height) const
{
  if (this->HoldsImage)
    this->Output->SetExtent(0, this->Nx - 1, 0, this->Ny - 1, 0, 0);
  else
    this->Output->SetExtent(0, -1, 0, -1, 0, -1);
  this->Output->SetSpacing(width / this->Nx, height / this->Ny, 1.0);
  this->Output->SetOrigin(
    -0.5 * width + 0.5 * width / this->Nx, -0.5 * height + 0.5 * height / this->Ny, 0.0);
}

void OutputImage::AdoptPointArray(
  const char* name, flowimaging::HugeVector<double>& image, bool scalars) const
{
  const std::size_t pixels = this->HoldsImage ? std::size_t(this->Nx) * this->Ny : 0;
  if (this->K != 1 || pixels == 0 || image.size() != pixels)
    return this->AddPointArray(name, { &image }, scalars);
  vtkNew<vtkDoubleArray> array;
  array->SetName(name);
  array->SetNumberOfComponents(1);
  array->SetArray(flowimaging::HugeRelease(image), vtkIdType(pixels), 0,
    vtkAbstractArray::VTK_DATA_ARRAY_USER_DEFINED);
  array->SetArrayFreeFunction(&flowimaging::HugeFree);
  if (scalars)
    this->Output->GetPointData()->SetScalars(array);
  else
    this->Output->GetPointData()->AddArray(array);
}

void OutputImage::AddPointArray(const char* name,
  std::initializer_list<const flowimaging::HugeVector<double>*> components, bool scalars) const
{
  const int nx = this->Nx, k = this->K, nxs = nx * k;
  vtkNew<vtkDoubleArray> array;
  array->SetName(name);
  array->SetNumberOfComponents(int(components.size()));
  // (Its memory from HugeAlloc, freed by the array: huge pages where the system gives
  // them, like the ray images it is made from.)
  const vtkIdType values = (this->HoldsImage ? vtkIdType(nx) * this->Ny : 0) * vtkIdType(components.size());
  if (values > 0)
  {
    array->SetArray(static_cast<double*>(flowimaging::HugeAlloc(std::size_t(values) * sizeof(double))),
      values, 0, vtkAbstractArray::VTK_DATA_ARRAY_USER_DEFINED);
    array->SetArrayFreeFunction(&flowimaging::HugeFree);
  }
  else
    array->SetNumberOfTuples(0);
  const double norm = 1.0 / (double(k) * k);
  // (Written through the array's own pointer: SetComponent, a virtual call per value,
  // cost more than the averages.)
  double* out = array->GetPointer(0);
  const int nc = int(components.size());
  int component = 0;
  for (const flowimaging::HugeVector<double>* fine : components)
  {
    // (Rows on the filter's threads: each pixel's average is its own.)
    ThreadedFor(0, this->HoldsImage ? this->Ny : 0, 16, [&](vtkIdType first, vtkIdType last) {
      for (int j = int(first); j < int(last); ++j)
        for (int i = 0; i < nx; ++i)
        {
          double sum = 0.0;
          for (int b = 0; b < k; ++b)
            for (int a = 0; a < k; ++a)
              sum += (*fine)[std::size_t(j * k + b) * nxs + std::size_t(i * k + a)];
          out[(std::size_t(j) * nx + i) * nc + component] = sum * norm;
        }
    });
    ++component;
  }
  if (scalars)
    this->Output->GetPointData()->SetScalars(array);
  else
    this->Output->GetPointData()->AddArray(array);
}

void AddString(vtkFieldData* fd, const char* name, const std::string& value)
{
  vtkNew<vtkStringArray> a;
  a->SetName(name);
  a->InsertNextValue(value);
  fd->AddArray(a);
}

void AddDoubles(vtkFieldData* fd, const char* name, const double* values, int n)
{
  vtkNew<vtkDoubleArray> a;
  a->SetName(name);
  a->SetNumberOfComponents(n);
  a->InsertNextTuple(values);
  fd->AddArray(a);
}

void AddDouble(vtkFieldData* fd, const char* name, double value)
{
  AddDoubles(fd, name, &value, 1);
}

void AddDisplayRange(vtkImageData* output, const Parallel& par, flowimaging::OpticalMode mode,
  flowimaging::IntensityScale scale)
{
  // -inf where there are no pixels: the max all-reduce then gives the image's range.
  std::array<double, 2> range = { -std::numeric_limits<double>::infinity(),
    -std::numeric_limits<double>::infinity() };
  auto intensity = vtkDoubleArray::SafeDownCast(output->GetPointData()->GetArray("Intensity"));
  if (intensity && intensity->GetNumberOfTuples() > 0)
    range = flowimaging::DisplayRange(
      std::size_t(intensity->GetNumberOfTuples()), intensity->GetPointer(0), mode, scale);
  par.AllMax(range.data(), 2);
  AddDoubles(output->GetFieldData(), "DisplayRange", range.data(), 2);
}

} // namespace flowimaging_vtk
