#include "vtkFlowImagingParallel.h"

#include <vtkCommunicator.h>
#include <vtkMultiProcessController.h>
#include <vtkMultiProcessStream.h>

#include <algorithm>

namespace flowimaging_vtk
{

Parallel::Parallel(vtkMultiProcessController* controller)
  : Controller(controller)
{
  if (controller && controller->GetNumberOfProcesses() > 1)
  {
    this->MyRank = controller->GetLocalProcessId();
    this->NumberOfRanks = controller->GetNumberOfProcesses();
  }
  else
    this->Controller = nullptr;
}

bool Parallel::AllOk(bool ok) const
{
  if (!this->Controller)
    return ok;
  int local = ok ? 1 : 0, global = 0;
  this->Controller->AllReduce(&local, &global, 1, vtkCommunicator::MIN_OP);
  return global == 1;
}

void Parallel::AllMin(double* values, int n) const
{
  if (!this->Controller)
    return;
  std::vector<double> in(values, values + n);
  this->Controller->AllReduce(in.data(), values, n, vtkCommunicator::MIN_OP);
}

void Parallel::AllMax(double* values, int n) const
{
  if (!this->Controller)
    return;
  std::vector<double> in(values, values + n);
  this->Controller->AllReduce(in.data(), values, n, vtkCommunicator::MAX_OP);
}

void Parallel::AllSum(double* values, std::size_t n) const
{
  if (!this->Controller || n == 0)
    return;
  std::vector<double> in(values, values + n);
  this->Controller->AllReduce(in.data(), values, vtkIdType(n), vtkCommunicator::SUM_OP);
}

namespace
{
// Gathers the named values, applies `reduce` to them in place, and puts them back.
template <typename Reduce>
void ReduceNamed(std::initializer_list<double*> values, Reduce&& reduce)
{
  std::vector<double> packed;
  packed.reserve(values.size());
  for (const double* v : values)
    packed.push_back(*v);
  reduce(packed);
  std::size_t i = 0;
  for (double* v : values)
    *v = packed[i++];
}
} // namespace

void Parallel::AllSum(std::initializer_list<double*> values) const
{
  ReduceNamed(values, [this](std::vector<double>& v) { this->AllSum(v); });
}

void Parallel::AllMax(std::initializer_list<double*> values) const
{
  ReduceNamed(values, [this](std::vector<double>& v) { this->AllMax(v.data(), int(v.size())); });
}

void Parallel::SumToRoot(double* values, std::size_t n) const
{
  if (!this->Controller || !this->IsParallel() || n == 0)
    return;
  std::vector<double> in(values, values + n);
  this->Controller->Reduce(in.data(), values, vtkIdType(n), vtkCommunicator::SUM_OP, 0);
}

void Parallel::Broadcast(std::string& text, int& number, int source) const
{
  if (!this->Controller)
    return;
  vtkMultiProcessStream stream;
  if (this->MyRank == source)
    stream << text << number;
  this->Controller->Broadcast(stream, source);
  if (this->MyRank != source)
    stream >> text >> number;
}

std::vector<double> Parallel::Exchange(
  const std::vector<std::vector<double>>& outgoing, double* bytesSent) const
{
  if (!this->Controller)
    return std::vector<double>(); // one process: nothing comes from other ranks
  // One gather per destination: symmetric, deadlock-free, and only the controller's
  // collectives (no point-to-point ordering to get wrong).
  const int p = this->NumberOfRanks;
  std::vector<double> received;
  for (int dest = 0; dest < p; ++dest)
  {
    const std::vector<double>& mine = outgoing[std::size_t(dest)];
    vtkIdType length = dest == this->MyRank ? 0 : vtkIdType(mine.size());
    std::vector<vtkIdType> lengths(std::size_t(p), 0);
    this->Controller->Gather(&length, lengths.data(), 1, dest);
    std::vector<vtkIdType> offsets(std::size_t(p), 0);
    vtkIdType total = 0;
    if (this->MyRank == dest)
      for (int r = 0; r < p; ++r)
      {
        offsets[std::size_t(r)] = total;
        total += lengths[std::size_t(r)];
      }
    std::vector<double> buffer(std::size_t(std::max<vtkIdType>(total, 1)));
    this->Controller->GatherV(
      mine.data(), buffer.data(), length, lengths.data(), offsets.data(), dest);
    if (this->MyRank == dest)
      received.assign(buffer.begin(), buffer.begin() + total);
    if (bytesSent)
      *bytesSent += double(length) * sizeof(double);
  }
  return received;
}

} // namespace flowimaging_vtk
