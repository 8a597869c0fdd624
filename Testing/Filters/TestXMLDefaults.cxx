// The server-manager XML defaults equal the C++ defaults, for every property of the filter
// and the phantom (Documentation/interface.md: "XML defaults equal the C++ defaults"). The
// XML is parsed here; the C++ values come from fresh objects' getters. A property with a
// default in the XML but no getter in the tables below fails the test, so new properties
// cannot slip by. A one-element string property without default_values starts empty in
// ParaView: its C++ default must be empty (or null) too. Then every XML enumeration entry
// must have its C++ convenience setter (SetOpticalModeToShadowgraph, ...) setting the
// entry's value: the names users see in the GUI and the C++ enums are one set.
#include "vtkFlowImagingFilter.h"
#include "vtkFlowImagingPhantom.h"

#include <vtkNew.h>
#include <vtkXMLDataElement.h>
#include <vtkXMLDataParser.h>

#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <map>
#include <sstream>
#include <string>
#include <vector>

namespace
{
using Getter = std::function<std::vector<double>()>;
using StringGetter = std::function<std::string()>;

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
    else if (tag == "StringVectorProperty" && p->GetAttribute("number_of_elements") &&
      std::string(p->GetAttribute("number_of_elements")) == "1" &&
      !p->GetAttribute("repeat_command"))
      out[p->GetAttribute("name")] = ""; // ParaView's initial value: the empty string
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
  const std::map<std::string, std::string>& skipped,
  const std::map<std::string, StringGetter>& strings = {})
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
    auto text = strings.find(name);
    if (text != strings.end())
    {
      const std::string cxx = text->second();
      const bool same = cxx == entry.second;
      std::printf("%s %s.%s xml '%s' c++ '%s'\n", same ? "ok  " : "FAIL", proxyName,
        name.c_str(), entry.second.c_str(), cxx.c_str());
      failures += same ? 0 : 1;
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

using Setters = std::map<std::string, std::function<void()>>;

// Every entry of every enumeration of the proxy's properties has a C++ convenience setter,
// Set<Property>To<Entry> with the entry's text in CamelCase, that sets the entry's value.
int CompareEnumerations(const char* file, const char* proxyName,
  const std::map<std::string, Getter>& getters, const Setters& setters)
{
  vtkNew<vtkXMLDataParser> parser;
  parser->SetFileName(file);
  vtkXMLDataElement* proxy = parser->Parse() ? FindProxy(parser->GetRootElement(), proxyName) : nullptr;
  if (!proxy)
  {
    std::printf("FAIL no proxy %s in %s\n", proxyName, file);
    return 1;
  }
  int failures = 0, entries = 0;
  for (int i = 0; i < proxy->GetNumberOfNestedElements(); ++i)
  {
    vtkXMLDataElement* property = proxy->GetNestedElement(i);
    vtkXMLDataElement* domain = property->FindNestedElementWithName("EnumerationDomain");
    if (!domain)
      continue;
    const std::string name = property->GetAttribute("name");
    for (int e = 0; e < domain->GetNumberOfNestedElements(); ++e)
    {
      vtkXMLDataElement* entry = domain->GetNestedElement(e);
      std::string camel;
      for (const char* c = entry->GetAttribute("text"); *c; ++c)
        if (std::isalnum(static_cast<unsigned char>(*c)))
          camel += *c;
      const std::string setter = "Set" + name + "To" + camel;
      const double value = std::atof(entry->GetAttribute("value"));
      ++entries;
      auto it = setters.find(setter);
      auto get = getters.find(name);
      if (it == setters.end() || get == getters.end())
      {
        std::printf("FAIL %s.%s = '%s': no %s in C++\n", proxyName, name.c_str(),
          entry->GetAttribute("text"), setter.c_str());
        ++failures;
        continue;
      }
      it->second();
      const double got = get->second()[0];
      std::printf("%s %s() sets %g (XML %g)\n", got == value ? "ok  " : "FAIL", setter.c_str(),
        got, value);
      failures += got == value ? 0 : 1;
    }
  }
  if (entries == 0 || int(setters.size()) != entries)
  {
    std::printf("FAIL %s: %d enumeration entries in the XML, %d setters in this test\n",
      proxyName, entries, int(setters.size()));
    ++failures;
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
    { "Interpolation", [F] { return std::vector<double>{ double(F->GetInterpolation()) }; } },
    { "Supersampling", [F] { return std::vector<double>{ double(F->GetSupersampling()) }; } },
    { "NumberOfRegions", [F] { return std::vector<double>{ double(F->GetNumberOfRegions()) }; } },
    { "ParallelStrategy", [F] { return std::vector<double>{ double(F->GetParallelStrategy()) }; } },
    { "ImageDerivativeScale", [F] { return std::vector<double>{ F->GetImageDerivativeScale() }; } },
    { "StepSize", [F] { return std::vector<double>{ F->GetStepSize() }; } },
    { "OverlapRule", [F] { return std::vector<double>{ double(F->GetOverlapRule()) }; } },
    { "ComputeOverlapLength", [F] { return std::vector<double>{ double(F->GetComputeOverlapLength()) }; } },
    { "CacheBetweenUpdates", [F] { return std::vector<double>{ double(F->GetCacheBetweenUpdates()) }; } },
    { "SceneModel", [F] { return std::vector<double>{ double(F->GetSceneModel()) }; } },
    { "RayModel", [F] { return std::vector<double>{ double(F->GetRayModel()) }; } },
    { "SchlierenCutoff", [F] { return std::vector<double>{ double(F->GetSchlierenCutoff()) }; } },
    { "GradedFilterWidth", [F] { return std::vector<double>{ F->GetGradedFilterWidth() }; } },
    { "ColourFilterRadius", [F] { return std::vector<double>{ F->GetColourFilterRadius() }; } },
    { "BackgroundDistance", [F] { return std::vector<double>{ F->GetBackgroundDistance() }; } },
    { "CameraDistance", [F] { return std::vector<double>{ F->GetCameraDistance() }; } },
    { "DotDiameter", [F] { return std::vector<double>{ F->GetDotDiameter() }; } },
    { "DotDensity", [F] { return std::vector<double>{ F->GetDotDensity() }; } },
    { "BackgroundSeed", [F] { return std::vector<double>{ double(F->GetBackgroundSeed()) }; } },
    { "CameraFocalLength", [F] { return std::vector<double>{ F->GetCameraFocalLength() }; } },
    { "CameraFNumber", [F] { return std::vector<double>{ F->GetCameraFNumber() }; } },
    { "BackgroundImageSize", [F] { return V(F->GetBackgroundImageSize(), 2); } },
    { "SpanLength", [F] { return std::vector<double>{ F->GetSpanLength() }; } },
    { "PeriodicCopies", [F] { return std::vector<double>{ double(F->GetPeriodicCopies()) }; } },
    { "AxisOrigin", [F] { return V(F->GetAxisOrigin(), 3); } },
    { "AxisDirection", [F] { return V(F->GetAxisDirection(), 3); } },
  };
  const std::map<std::string, std::string> filterSkipped = {
    { "DensityArray",
      "array selection: the XML picks 'Density' when present, C++ the density-like rule" },
  };
  const std::map<std::string, StringGetter> filterStrings = {
    { "BackgroundImageFile",
      [F] { return std::string(F->GetBackgroundImageFile() ? F->GetBackgroundImageFile() : ""); } },
  };
  int failures = 0;
  failures += Compare(argv[1], "ComputationalFlowImaging", filter, filterSkipped, filterStrings);
  const Setters filterSetters = {
    { "SetOpticalModeToShadowgraph", [F] { F->SetOpticalModeToShadowgraph(); } },
    { "SetOpticalModeToSchlieren", [F] { F->SetOpticalModeToSchlieren(); } },
    { "SetOpticalModeToInterferogram", [F] { F->SetOpticalModeToInterferogram(); } },
    { "SetOpticalModeToOpticalPathDifference",
      [F] { F->SetOpticalModeToOpticalPathDifference(); } },
    { "SetIntensityScaleToRelative", [F] { F->SetIntensityScaleToRelative(); } },
    { "SetIntensityScaleToPhysical", [F] { F->SetIntensityScaleToPhysical(); } },
    { "SetFringeOrientationToVertical", [F] { F->SetFringeOrientationToVertical(); } },
    { "SetFringeOrientationToHorizontal", [F] { F->SetFringeOrientationToHorizontal(); } },
    { "SetIntegrationMethodToExact", [F] { F->SetIntegrationMethodToExact(); } },
    { "SetIntegrationMethodToFixedStep", [F] { F->SetIntegrationMethodToFixedStep(); } },
    { "SetDerivativeMethodToImageSpace", [F] { F->SetDerivativeMethodToImageSpace(); } },
    { "SetDerivativeMethodToFieldSpace", [F] { F->SetDerivativeMethodToFieldSpace(); } },
    { "SetInterpolationToLinear", [F] { F->SetInterpolationToLinear(); } },
    { "SetInterpolationToQuadratic", [F] { F->SetInterpolationToQuadratic(); } },
    { "SetParallelStrategyToAuto", [F] { F->SetParallelStrategyToAuto(); } },
    { "SetParallelStrategyToRegionPartition", [F] { F->SetParallelStrategyToRegionPartition(); } },
    { "SetParallelStrategyToSumComposite", [F] { F->SetParallelStrategyToSumComposite(); } },
    { "SetOverlapRuleToFinestCell", [F] { F->SetOverlapRuleToFinestCell(); } },
    { "SetOverlapRuleToBlockOrder", [F] { F->SetOverlapRuleToBlockOrder(); } },
    { "SetOverlapRuleToCountAll", [F] { F->SetOverlapRuleToCountAll(); } },
    { "SetSceneModelToVolume", [F] { F->SetSceneModelToVolume(); } },
    { "SetSceneModelToPlanar", [F] { F->SetSceneModelToPlanar(); } },
    { "SetSceneModelToAxisymmetric", [F] { F->SetSceneModelToAxisymmetric(); } },
    { "SetRayModelToStraight", [F] { F->SetRayModelToStraight(); } },
    { "SetRayModelToRefracted", [F] { F->SetRayModelToRefracted(); } },
    { "SetSchlierenCutoffToKnifeEdge", [F] { F->SetSchlierenCutoffToKnifeEdge(); } },
    { "SetSchlierenCutoffToGradedFilter", [F] { F->SetSchlierenCutoffToGradedFilter(); } },
    { "SetSchlierenCutoffToColourFilter", [F] { F->SetSchlierenCutoffToColourFilter(); } },
    { "SetOpticalModeToBackgroundOrientedSchlieren",
      [F] { F->SetOpticalModeToBackgroundOrientedSchlieren(); } },
  };
  if (F->GetNumberOfSpecies() != 0)
  {
    std::printf("FAIL the filter starts with species\n");
    ++failures;
  }
  // Repeatable properties have no default_values: the XML starts them empty
  // (number_of_elements 0), and so must the C++.
  if (F->GetNumberOfSymmetryPlanes() != 0)
  {
    std::printf("FAIL the filter starts with symmetry planes\n");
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
  // (After the defaults: the setters change the objects.)
  failures += CompareEnumerations(argv[1], "ComputationalFlowImaging", filter, filterSetters);
  const Setters phantomSetters = {
    { "SetObjectTypeToGaussian", [P] { P->SetObjectTypeToGaussian(); } },
    { "SetObjectTypeToAnisotropicGaussian", [P] { P->SetObjectTypeToAnisotropicGaussian(); } },
    { "SetObjectTypeToUniformSphere", [P] { P->SetObjectTypeToUniformSphere(); } },
    { "SetObjectTypeToHypersonicSphere", [P] { P->SetObjectTypeToHypersonicSphere(); } },
    { "SetObjectTypeToSphericalShell", [P] { P->SetObjectTypeToSphericalShell(); } },
    { "SetObjectTypeToLuneburgLens", [P] { P->SetObjectTypeToLuneburgLens(); } },
    { "SetObjectTypeToLinearGradient", [P] { P->SetObjectTypeToLinearGradient(); } },
    { "SetGridTypeToImageData", [P] { P->SetGridTypeToImageData(); } },
    { "SetGridTypeToCurvilinearMultiblock", [P] { P->SetGridTypeToCurvilinearMultiblock(); } },
    { "SetGridTypeToUnstructuredTetrahedra", [P] { P->SetGridTypeToUnstructuredTetrahedra(); } },
    { "SetGridTypeToOversetBoxes", [P] { P->SetGridTypeToOversetBoxes(); } },
    { "SetGridTypeToOversetBoxesBlanked", [P] { P->SetGridTypeToOversetBoxesBlanked(); } },
    { "SetGridTypeToYinYangShell", [P] { P->SetGridTypeToYinYangShell(); } },
    { "SetGridTypeToPlanarQuads", [P] { P->SetGridTypeToPlanarQuads(); } },
    { "SetGridTypeToPlanarTriangles", [P] { P->SetGridTypeToPlanarTriangles(); } },
    { "SetGridTypeToAxisymmetricQuads", [P] { P->SetGridTypeToAxisymmetricQuads(); } },
    { "SetGridTypeToAxisymmetricTriangles", [P] { P->SetGridTypeToAxisymmetricTriangles(); } },
  };
  failures += CompareEnumerations(argv[2], "FlowImagingPhantom", phantom, phantomSetters);
  std::printf("%d failure(s)\n", failures);
  return failures == 0 ? 0 : 1;
}
