// The server-manager XML defaults equal the C++ defaults, for every property of the filter
// and the phantom (Documentation/interface.md: "XML defaults equal the C++ defaults"). The
// XML is parsed here; the C++ values come from fresh objects' getters. A property with a
// default in the XML but no getter in the tables below fails the test, so new properties
// cannot slip by.
#include "vtkFlowImagingFilter.h"
#include "vtkFlowImagingPhantom.h"

#include <vtkNew.h>
#include <vtkXMLDataElement.h>
#include <vtkXMLDataParser.h>

#include <cmath>
#include <cstdio>
#include <functional>
#include <map>
#include <sstream>
#include <string>
#include <vector>

namespace
{
using Getter = std::function<std::vector<double>()>;

template <typename T>
std::vector<double> V(const T* v, int n)
{
  return std::vector<double>(v, v + n);
}

// Properties of a proxy element: name -> default_values (only those that have one).
std::map<std::string, std::string> Defaults(vtkXMLDataElement* proxy)
{
  std::map<std::string, std::string> out;
  for (int i = 0; i < proxy->GetNumberOfNestedElements(); ++i)
  {
    vtkXMLDataElement* p = proxy->GetNestedElement(i);
    const std::string tag = p->GetName();
    if (tag.find("VectorProperty") == std::string::npos)
      continue;
    if (const char* d = p->GetAttribute("default_values"))
      out[p->GetAttribute("name")] = d;
  }
  return out;
}

vtkXMLDataElement* FindProxy(vtkXMLDataElement* root, const std::string& name)
{
  if (!root)
    return nullptr;
  if (root->GetAttribute("name") && name == root->GetAttribute("name") &&
    std::string(root->GetName()).find("Proxy") != std::string::npos)
    return root;
  for (int i = 0; i < root->GetNumberOfNestedElements(); ++i)
    if (vtkXMLDataElement* e = FindProxy(root->GetNestedElement(i), name))
      return e;
  return nullptr;
}

int Compare(const char* file, const char* proxyName, const std::map<std::string, Getter>& getters,
  const std::map<std::string, std::string>& skipped)
{
  vtkNew<vtkXMLDataParser> parser;
  parser->SetFileName(file);
  if (!parser->Parse())
  {
    std::printf("FAIL cannot parse %s\n", file);
    return 1;
  }
  vtkXMLDataElement* proxy = FindProxy(parser->GetRootElement(), proxyName);
  if (!proxy)
  {
    std::printf("FAIL no proxy %s in %s\n", proxyName, file);
    return 1;
  }
  int failures = 0;
  for (const auto& entry : Defaults(proxy))
  {
    const std::string& name = entry.first;
    if (skipped.count(name))
    {
      std::printf("skip %s.%s (%s)\n", proxyName, name.c_str(), skipped.at(name).c_str());
      continue;
    }
    auto it = getters.find(name);
    if (it == getters.end())
    {
      std::printf("FAIL %s.%s has an XML default but no C++ getter in this test\n", proxyName,
        name.c_str());
      ++failures;
      continue;
    }
    std::istringstream in(entry.second);
    std::vector<double> xml;
    double x;
    while (in >> x)
      xml.push_back(x);
    const std::vector<double> cxx = it->second();
    bool same = xml.size() == cxx.size();
    for (std::size_t k = 0; same && k < xml.size(); ++k)
      same = std::fabs(xml[k] - cxx[k]) <= 1e-15 * std::fmax(1.0, std::fabs(cxx[k]));
    std::ostringstream c;
    for (double v : cxx)
      c << v << " ";
    std::printf("%s %s.%s xml '%s' c++ '%s'\n", same ? "ok  " : "FAIL", proxyName, name.c_str(),
      entry.second.c_str(), c.str().c_str());
    failures += same ? 0 : 1;
  }
  return failures;
}
} // namespace

int main(int argc, char* argv[])
{
  if (argc < 3)
  {
    std::printf("usage: TestXMLDefaults FlowImagingFilter.xml FlowImagingPhantom.xml\n");
    return 2;
  }
  vtkNew<vtkFlowImagingFilter> f;
  vtkFlowImagingFilter* F = f;
  const std::map<std::string, Getter> filter = {
    { "OpticalMode", [F] { return std::vector<double>{ double(F->GetOpticalMode()) }; } },
    { "IntensityScale", [F] { return std::vector<double>{ double(F->GetIntensityScale()) }; } },
    { "ViewDirection", [F] { return V(F->GetViewDirection(), 3); } },
    { "ViewUp", [F] { return V(F->GetViewUp(), 3); } },
    { "UseInputCenter", [F] { return std::vector<double>{ double(F->GetUseInputCenter()) }; } },
    { "ImageCenter", [F] { return V(F->GetImageCenter(), 3); } },
    { "ImageSize", [F] { return V(F->GetImageSize(), 2); } },
    { "Resolution", [F] { return V(F->GetResolution(), 2); } },
    { "GladstoneDaleConstant", [F] { return std::vector<double>{ F->GetGladstoneDaleConstant() }; } },
    { "ReferenceDensity", [F] { return std::vector<double>{ F->GetReferenceDensity() }; } },
    { "Wavelength", [F] { return std::vector<double>{ F->GetWavelength() }; } },
    { "FringeTilt", [F] { return std::vector<double>{ F->GetFringeTilt() }; } },
    { "FringeOrientation", [F] { return std::vector<double>{ double(F->GetFringeOrientation()) }; } },
    { "KnifeEdgeAngle", [F] { return std::vector<double>{ F->GetKnifeEdgeAngle() }; } },
    { "ScreenDistance", [F] { return std::vector<double>{ F->GetScreenDistance() }; } },
    { "FocalLength", [F] { return std::vector<double>{ F->GetFocalLength() }; } },
    { "SourceImageHeight", [F] { return std::vector<double>{ F->GetSourceImageHeight() }; } },
    { "CutoffHeight", [F] { return std::vector<double>{ F->GetCutoffHeight() }; } },
    { "IntegrationMethod", [F] { return std::vector<double>{ double(F->GetIntegrationMethod()) }; } },
    { "DerivativeMethod", [F] { return std::vector<double>{ double(F->GetDerivativeMethod()) }; } },
    { "Supersampling", [F] { return std::vector<double>{ double(F->GetSupersampling()) }; } },
    { "NumberOfRegions", [F] { return std::vector<double>{ double(F->GetNumberOfRegions()) }; } },
    { "ParallelStrategy", [F] { return std::vector<double>{ double(F->GetParallelStrategy()) }; } },
    { "ImageDerivativeScale", [F] { return std::vector<double>{ F->GetImageDerivativeScale() }; } },
    { "StepSize", [F] { return std::vector<double>{ F->GetStepSize() }; } },
    { "OverlapRule", [F] { return std::vector<double>{ double(F->GetOverlapRule()) }; } },
    { "ComputeOverlapLength", [F] { return std::vector<double>{ double(F->GetComputeOverlapLength()) }; } },
  };
  const std::map<std::string, std::string> filterSkipped = {
    { "DensityArray",
      "array selection: the XML picks 'Density' when present, C++ the density-like rule" },
  };
  int failures = 0;
  failures += Compare(argv[1], "ComputationalFlowImaging", filter, filterSkipped);
  if (F->GetNumberOfSpecies() != 0)
  {
    std::printf("FAIL the filter starts with species\n");
    ++failures;
  }

  vtkNew<vtkFlowImagingPhantom> p;
  vtkFlowImagingPhantom* P = p;
  const std::map<std::string, Getter> phantom = {
    { "ObjectType", [P] { return std::vector<double>{ double(P->GetObjectType()) }; } },
    { "GridType", [P] { return std::vector<double>{ double(P->GetGridType()) }; } },
    { "Bounds", [P] { return V(P->GetBounds(), 6); } },
    { "FineBoxBounds", [P] { return V(P->GetFineBoxBounds(), 6); } },
    { "Dimensions", [P] { return V(P->GetDimensions(), 3); } },
    { "BlockDivisions", [P] { return V(P->GetBlockDivisions(), 3); } },
    { "WarpAmplitude", [P] { return std::vector<double>{ P->GetWarpAmplitude() }; } },
    { "Amplitude", [P] { return std::vector<double>{ P->GetAmplitude() }; } },
    { "BackgroundDensity", [P] { return std::vector<double>{ P->GetBackgroundDensity() }; } },
    { "Center", [P] { return V(P->GetCenter(), 3); } },
    { "Width", [P] { return std::vector<double>{ P->GetWidth() }; } },
    { "Widths", [P] { return V(P->GetWidths(), 3); } },
    { "ShellRadii", [P] { return V(P->GetShellRadii(), 2); } },
    { "MachNumber", [P] { return std::vector<double>{ P->GetMachNumber() }; } },
    { "SpecificHeatRatio", [P] { return std::vector<double>{ P->GetSpecificHeatRatio() }; } },
    { "FlowDirection", [P] { return V(P->GetFlowDirection(), 3); } },
  };
  failures += Compare(argv[2], "FlowImagingPhantom", phantom, {});
  std::printf("%d failure(s)\n", failures);
  return failures == 0 ? 0 : 1;
}
