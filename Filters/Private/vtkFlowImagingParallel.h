// vtkFlowImagingParallel: the collectives of vtkFlowImagingFilter over MPI ranks.
// VTK-side helper, not wrapped. The controller is passed in, never looked up here; a null
// or one-process controller makes every operation the serial identity. Every function is a
// collective: all ranks call it, in the same order, with or without data.
#ifndef vtkFlowImagingParallel_h
#define vtkFlowImagingParallel_h

#include <cstddef>
#include <cstdint>
#include <initializer_list>
#include <string>
#include <vector>

class vtkMultiProcessController;

namespace flowimaging_vtk
{

class Parallel
{
public:
  explicit Parallel(vtkMultiProcessController* controller);

  int Rank() const { return this->MyRank; }
  int Size() const { return this->NumberOfRanks; }
  bool IsParallel() const { return this->NumberOfRanks > 1; }

  /// True on every rank when `ok` is true on every rank (logical AND all-reduce).
  bool AllOk(bool ok) const;

  /// Element-wise all-reduce in place.
  void AllMin(double* values, int n) const;
  void AllMax(double* values, int n) const;
  void AllSum(double* values, std::size_t n) const;
  void AllSum(std::vector<double>& values) const { this->AllSum(values.data(), values.size()); }
  /// The same for named values (e.g. the fields of a counts struct), reduced in one call:
  /// par.AllSum({ &counts.Owned, &counts.Blanked }).
  void AllSum(std::initializer_list<double*> values) const;
  void AllMax(std::initializer_list<double*> values) const;

  /// Sum of values[0 .. n) over ranks, onto rank 0 (other ranks' values are left
  /// unspecified; one rank: nothing to do). n must be the same on every rank.
  void SumToRoot(double* values, std::size_t n) const;

  /// The string and number of rank `source` (a rank id agreed by all), on every rank.
  void Broadcast(std::string& text, int& number, int source) const;

  /// All-to-all exchange of double records: outgoing[r] goes to rank r (outgoing[Rank()],
  /// to itself, is not sent); returns what the other ranks sent to this one, concatenated
  /// in rank order (empty on one process). Adds the bytes this rank sent to *bytesSent.
  std::vector<double> Exchange(const std::vector<std::vector<double>>& outgoing,
    double* bytesSent) const;

private:
  vtkMultiProcessController* Controller;
  int MyRank = 0;
  int NumberOfRanks = 1;
};

} // namespace flowimaging_vtk
#endif
