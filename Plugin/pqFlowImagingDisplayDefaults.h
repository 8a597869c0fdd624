/**
 * @class   pqFlowImagingDisplayDefaults
 * @brief   GUI only: shows the Computational Flow Imaging output as a grey 2-D picture on Apply.
 *
 * An auto-start component of the FlowImaging plugin (paraview_plugin_add_auto_start), so it
 * exists only in the ParaView GUI; pvpython and pvbatch never create it (there
 * flowimaging.show_image does the same by hand).
 *
 * It watches the pipeline: for every representation of a ComputationalFlowImaging filter
 * (group "filters") in a render view (XML name "RenderView"), when its data have been
 * updated for the first time, and again whenever they are updated after one of the filter's
 * properties got a new value (Apply in the properties panel, or a property set from
 * Python; not a new time step alone, so that the user's own changes to the map stay until
 * the filter changes), it sets
 *
 * - the Slice representation (ServerManager/FlowImagingFilter.xml also asks for it through
 *   the <RepresentationType view="RenderView" type="Slice"/> hint),
 * - colouring by the point array "Intensity" (the image of the chosen Optical Mode),
 * - the "Grayscale" preset on that array's colour map, with AutomaticRescaleRangeMode
 *   "Never" so that ParaView keeps the range set here,
 * - the range: the filter's field data "DisplayRange" (Filters/Core/DisplayRange.h, the
 *   one definition of the rule, which flowimaging.show_image applies too): Schlieren and
 *   Shadowgraph in the Relative Intensity Scale: symmetric about 0, [-v, v] with v the
 *   99.5th percentile of |Intensity|; Interferogram: [0, 1]; anything else: the data
 *   range. It is read from the output's data information, which the server gathers, so a
 *   builtin session and a separate server give the same range.
 *
 * When the representation is new (the first Apply, or the filter shown in another render
 * view) it also sets the view's 2-D interaction mode and a camera facing the image (the
 * image lies in the z = 0 plane of image-plane coordinates: camera at +z looking along -z,
 * up +y) and resets the camera to the visible data. A later Apply leaves the camera as the
 * user has set it.
 */
#ifndef pqFlowImagingDisplayDefaults_h
#define pqFlowImagingDisplayDefaults_h

#include <QObject>

class pqDataRepresentation;
class pqRepresentation;

class pqFlowImagingDisplayDefaults : public QObject
{
  Q_OBJECT
  typedef QObject Superclass;

public:
  pqFlowImagingDisplayDefaults(QObject* parent = nullptr);
  ~pqFlowImagingDisplayDefaults() override;

  /** Called by the plugin's auto-start interface when the plugin is loaded in the GUI. */
  void startup();
  /** Called when the GUI exits or the plugin is unloaded. */
  void shutdown();

  /**
   * True for a representation of a ComputationalFlowImaging filter in a render view.
   */
  static bool isFlowImagingImageInRenderView(pqRepresentation* representation);

  /**
   * Apply the defaults above to the representation now (Slice, Intensity, Grayscale, the
   * mode's range; with `camera`, also 2-D interaction and the camera facing the image).
   * Returns false, changing nothing, when the representation is not one of a
   * ComputationalFlowImaging filter in a render view or its data have no point array
   * "Intensity" yet. Does not render.
   */
  static bool applyDefaults(pqDataRepresentation* representation, bool camera);

private Q_SLOTS:
  void onRepresentationAdded(pqRepresentation* representation);
  void onDataUpdated();

private:
  Q_DISABLE_COPY(pqFlowImagingDisplayDefaults)
};

#endif
