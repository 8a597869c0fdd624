#include "vtkFlowImagingBackground.h"

#include "Optics.h"

#include <vtkCommand.h>
#include <vtkDataArray.h>
#include <vtkImageData.h>
#include <vtkImageReader2.h>
#include <vtkImageReader2Collection.h>
#include <vtkImageReader2Factory.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkSmartPointer.h>
#include <vtkType.h>
#include <vtksys/SystemTools.hxx>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <iterator>
#include <sstream>

namespace flowimaging_vtk
{

namespace
{
// Collects the reader's error and warning messages instead of printing them: they go into
// the filter's one error.
class MessageCollector : public vtkCommand
{
public:
  static MessageCollector* New() { return new MessageCollector; }
  void Execute(vtkObject*, unsigned long event, void* data) override
  {
    if (event == vtkCommand::ErrorEvent)
      this->Failed = true;
    if (data)
    {
      std::string text = static_cast<const char*>(data);
      // The reader's description ("vtkPNGReader (0x...): ") is left out.
      while (!text.empty() && (text.back() == '\n' || text.back() == ' '))
        text.pop_back();
      const std::size_t colon = text.find("): ");
      if (colon != std::string::npos)
        text = text.substr(colon + 3);
      if (!text.empty())
        this->Text += (this->Text.empty() ? "" : "; ") + text;
    }
  }
  bool Failed = false;
  std::string Text;
};

// The reader of the first of the factory's registered readers that can read `file` (as
// vtkImageReader2Factory::CreateImageReader2 picks it), asked quietly: some readers warn
// while they look at a file that is not theirs.
vtkSmartPointer<vtkImageReader2> FindReader(const std::string& file)
{
  vtkNew<vtkImageReader2Collection> readers;
  vtkImageReader2Factory::GetRegisteredReaders(readers);
  vtkNew<MessageCollector> quiet;
  vtkCollectionSimpleIterator it;
  readers->InitTraversal(it);
  while (vtkImageReader2* candidate = readers->GetNextImageReader2(it))
  {
    const unsigned long errors = candidate->AddObserver(vtkCommand::ErrorEvent, quiet);
    const unsigned long warnings = candidate->AddObserver(vtkCommand::WarningEvent, quiet);
    const int can = candidate->CanReadFile(file.c_str());
    candidate->RemoveObserver(errors);
    candidate->RemoveObserver(warnings);
    if (can > 0)
      return vtkSmartPointer<vtkImageReader2>::Take(candidate->NewInstance());
  }
  return nullptr;
}

// The chunks of a PNG file, before vtkPNGReader sees it (which fails hard on a file that
// ends early or is damaged: libpng's error is not caught there): the signature, then
// chunks of a 4-byte big-endian length, a type, the data and a CRC-32 of type and data,
// IHDR first and IEND last, each within the file. Empty when sound, else the problem.
std::string CheckPNG(const std::string& file)
{
  std::ifstream in(file, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const auto byte = [&](std::size_t i) { return static_cast<std::uint8_t>(bytes[i]); };
  static const std::uint8_t signature[8] = { 137, 80, 78, 71, 13, 10, 26, 10 };
  if (bytes.size() < 8 || !std::equal(signature, signature + 8, bytes.begin(),
                            [](std::uint8_t a, char b) { return a == std::uint8_t(b); }))
    return "has no PNG signature";
  std::uint32_t table[256];
  for (std::uint32_t n = 0; n < 256; ++n)
  {
    std::uint32_t c = n;
    for (int k = 0; k < 8; ++k)
      c = (c & 1u) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
    table[n] = c;
  }
  std::size_t at = 8;
  bool first = true;
  while (true)
  {
    if (at + 12 > bytes.size())
      return "ends early (a damaged or truncated PNG file: no IEND chunk)";
    const std::size_t length = (std::size_t(byte(at)) << 24) | (std::size_t(byte(at + 1)) << 16) |
      (std::size_t(byte(at + 2)) << 8) | std::size_t(byte(at + 3));
    if (length > bytes.size() - at - 12)
      return "ends early (a damaged or truncated PNG file: a chunk runs past its end)";
    const std::string type = bytes.substr(at + 4, 4);
    std::uint32_t crc = 0xFFFFFFFFu;
    for (std::size_t i = at + 4; i < at + 8 + length; ++i)
      crc = table[(crc ^ byte(i)) & 0xFFu] ^ (crc >> 8);
    crc ^= 0xFFFFFFFFu;
    const std::size_t c = at + 8 + length;
    const std::uint32_t stored = (std::uint32_t(byte(c)) << 24) |
      (std::uint32_t(byte(c + 1)) << 16) | (std::uint32_t(byte(c + 2)) << 8) |
      std::uint32_t(byte(c + 3));
    if (crc != stored)
      return "is damaged (the CRC of its PNG chunk '" + type + "' does not match)";
    if (first && type != "IHDR")
      return "is damaged (a PNG file starts with its IHDR chunk)";
    first = false;
    if (type == "IEND")
      return std::string();
    at = c + 4;
  }
}

// The brightness of a stored value: integers over their type's largest value, floats as
// they are, clamped to [0, 1].
double Brightness(double value, bool integer, double top)
{
  const double b = integer ? value / top : value;
  return std::isfinite(b) ? std::min(std::max(b, 0.0), 1.0) : 0.0;
}
}

bool ReadBackgroundPicture(const std::string& file, BackgroundPicture& picture, std::string* error)
{
  const auto fail = [&](const std::string& problem) {
    picture.Clear();
    if (error)
      *error = "BackgroundImageFile '" + file + "' " + problem;
    return false;
  };
  if (!vtksys::SystemTools::FileExists(file))
    return fail("does not exist");
  if (vtksys::SystemTools::FileIsDirectory(file))
    return fail("is a directory, not an image file");
  const long long time = static_cast<long long>(vtksys::SystemTools::ModifiedTime(file));
  const long long size = static_cast<long long>(vtksys::SystemTools::FileLength(file));
  if (!picture.Empty() && picture.File == file && picture.FileTime == time &&
    picture.FileSize == size)
    return true; // read before, unchanged since
  picture.Clear();
  vtkSmartPointer<vtkImageReader2> reader = FindReader(file);
  if (!reader)
    return fail("is not an image file that VTK can read (PNG, JPEG, TIFF, BMP, PNM, ...)");
  if (reader->IsA("vtkPNGReader"))
  {
    const std::string problem = CheckPNG(file);
    if (!problem.empty())
      return fail(problem);
  }
  vtkNew<MessageCollector> messages;
  reader->AddObserver(vtkCommand::ErrorEvent, messages);
  reader->AddObserver(vtkCommand::WarningEvent, messages);
  reader->SetFileName(file.c_str());
  reader->Update();
  vtkImageData* image = reader->GetOutput();
  if (messages->Failed || reader->GetErrorCode() != 0)
    return fail("could not be read as " + std::string(reader->GetDescriptiveName()) +
      (messages->Text.empty() ? std::string() : ": " + messages->Text));
  int dims[3] = { 0, 0, 0 };
  if (image)
    image->GetDimensions(dims);
  vtkDataArray* scalars = image ? image->GetPointData()->GetScalars() : nullptr;
  if (!scalars || dims[0] < 1 || dims[1] < 1 || dims[2] < 1 ||
    scalars->GetNumberOfTuples() != vtkIdType(dims[0]) * dims[1] * dims[2])
    return fail("holds no pixels");
  if (dims[2] > 1)
  {
    std::ostringstream text;
    text << "is a volume of " << dims[2] << " slices: a 2-D picture is needed";
    return fail(text.str());
  }
  const int components = scalars->GetNumberOfComponents();
  if (components < 1 || components > 4)
  {
    std::ostringstream text;
    text << "has " << components << " components per pixel (1 to 4 are read: grey, grey and "
         << "alpha, RGB, RGBA)";
    return fail(text.str());
  }
  const int type = scalars->GetDataType();
  const bool integer = type != VTK_FLOAT && type != VTK_DOUBLE;
  const double top = integer ? scalars->GetDataTypeMax() : 1.0;
  const vtkIdType n = scalars->GetNumberOfTuples();
  picture.Luminance.resize(std::size_t(n));
  for (vtkIdType p = 0; p < n; ++p)
  {
    if (components >= 3)
    {
      const double rgb[3] = { Brightness(scalars->GetComponent(p, 0), integer, top),
        Brightness(scalars->GetComponent(p, 1), integer, top),
        Brightness(scalars->GetComponent(p, 2), integer, top) };
      picture.Luminance[std::size_t(p)] = std::min(std::max(flowimaging::Luminance(rgb), 0.0), 1.0);
    }
    else
      picture.Luminance[std::size_t(p)] = Brightness(scalars->GetComponent(p, 0), integer, top);
  }
  picture.Width = dims[0];
  picture.Height = dims[1];
  picture.File = file;
  picture.FileTime = time;
  picture.FileSize = size;
  return true;
}

} // namespace flowimaging_vtk
