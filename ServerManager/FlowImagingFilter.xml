<ServerManagerConfiguration>
  <ProxyGroup name="filters">
    <SourceProxy name="ComputationalFlowImaging" class="vtkFlowImagingFilter"
                 label="Computational Flow Imaging">
      <Documentation
        short_help="Synthetic shadowgraph, schlieren and interferogram of a 3-D density field or a planar 2-D solution."
        long_help="Casts parallel straight rays through the data along the view direction and integrates the refractive-index excess n - n0 = K rho - K0 rho0 exactly, cell by cell, to make the image a shadowgraph, schlieren system or interferometer would record (Wu, Le and He 2002).">
        Computational Flow Imaging renders the optical path difference (OPD) of every ray of a
        parallel beam through a 3-D CFD solution, and from it a shadowgraph (Laplacian of the
        OPD), a schlieren image (knife-edge component of the ray deflection) or an
        interferogram (cos^2 of the fringe number). Input: any 3-D data set or multiblock
        (structured, rectilinear, image, unstructured) with density as point or cell data;
        with Scene Model Planar, a planar 2-D solution imaged along its span.
        Output: a 2-D image in image-plane coordinates (origin at the image centre), with
        the arrays Intensity and OpticalPathDifference (m), plus Deflection (rad) for
        schlieren, FringeNumber for interferograms and LaplacianOPD (1/m) for shadowgraphs.
        Lengths are taken in metres, K in m^3/kg.
      </Documentation>

      <InputProperty name="Input" command="SetInputConnection">
        <ProxyGroupDomain name="groups">
          <Group name="sources" />
          <Group name="filters" />
        </ProxyGroupDomain>
        <DataTypeDomain name="input_type" composite_data_supported="1">
          <DataType value="vtkDataSet" />
          <DataType value="vtkCompositeDataSet" />
        </DataTypeDomain>
        <InputArrayDomain name="input_array" attribute_type="any" number_of_components="1" />
        <Documentation>A 3-D data set or composite data set carrying density (2-D in one plane for Scene Model Planar).</Documentation>
      </InputProperty>

      <StringVectorProperty name="DensityArray" label="Density Array"
                            command="SetInputArrayToProcess"
                            number_of_elements="5" element_types="0 0 0 0 2"
                            default_values="Density">
        <ArrayListDomain name="array_list" attribute_type="Scalars" input_domain_name="input_array">
          <RequiredProperties>
            <Property name="Input" function="Input" />
          </RequiredProperties>
        </ArrayListDomain>
        <Documentation>
          Density rho (point or cell data, one component; same unit as Reference Density).
          Defaults to the array named Density when there is one, else the active scalars.
        </Documentation>
      </StringVectorProperty>

      <IntVectorProperty name="OpticalMode" label="Optical Mode" command="SetOpticalMode"
                         number_of_elements="1" default_values="1">
        <EnumerationDomain name="enum">
          <Entry value="0" text="Shadowgraph" />
          <Entry value="1" text="Schlieren" />
          <Entry value="2" text="Interferogram" />
          <Entry value="3" text="Optical Path Difference" />
          <Entry value="4" text="Background-Oriented Schlieren" />
        </EnumerationDomain>
        <Documentation>
          Shadowgraph: Laplacian of the OPD (eq. 2.1). Schlieren: deflection across the knife
          edge (eqs. 2.2-2.3). Interferogram: cos^2(pi F), F the fringe number (eqs. 2.4-2.9).
          Optical Path Difference: the OPD itself, in metres. Background-Oriented
          Schlieren: a random-dot background (or the picture of Background Image File) at
          Background Distance behind the flow, seen by a camera at Camera Distance in front
          of it: the distorted background (Intensity), the reference one and the dots'
          apparent displacement in pixels.
        </Documentation>
      </IntVectorProperty>

      <IntVectorProperty name="RayModel" label="Ray Model" command="SetRayModel"
                         number_of_elements="1" default_values="0">
        <EnumerationDomain name="enum">
          <Entry value="0" text="Straight" />
          <Entry value="1" text="Refracted" />
        </EnumerationDomain>
        <Documentation>
          Straight (default): straight rays along the view, valid while rays drift less
          than a pixel inside the object (field data RayDisplacementOverPixel). Refracted:
          every ray bent by the index field (d/ds (n dr/ds) = grad n), traced cell to cell,
          and the image formed from where the rays land: the Physical shadowgraph on the
          screen at Screen Distance (caustics included), the Physical schlieren image from
          the exit angles at the knife edge, interferograms from the optical path along the
          bent rays. Not with the Axisymmetric scene model, Quadratic interpolation, Fixed
          Step integration or Compute Overlap Length. Every rank's cells are gathered on
          rank 0, which traces the rays.
        </Documentation>
        <Hints>
          <PropertyWidgetDecorator type="GenericDecorator" mode="visibility"
                                   property="SceneModel" value="2" inverse="1" />
        </Hints>
      </IntVectorProperty>

      <IntVectorProperty name="IntensityScale" label="Intensity Scale" command="SetIntensityScale"
                         number_of_elements="1" default_values="0">
        <EnumerationDomain name="enum">
          <Entry value="0" text="Relative" />
          <Entry value="1" text="Physical" />
        </EnumerationDomain>
        <Documentation>
          Relative: the paper's proportional integrals (schlieren: deflection in rad;
          shadowgraph: Laplacian of the OPD in 1/m). Physical: I/I0 of the optical system
          (schlieren: clamp(1 + f eps / a, 0, h / a); shadowgraph: 1 - L lap OPD).
          Interferograms and OPD images are the same in both.
        </Documentation>
      </IntVectorProperty>

      <IntVectorProperty name="SceneModel" label="Scene Model" command="SetSceneModel"
                         number_of_elements="1" default_values="0">
        <EnumerationDomain name="enum">
          <Entry value="0" text="Volume" />
          <Entry value="1" text="Planar" />
          <Entry value="2" text="Axisymmetric" />
        </EnumerationDomain>
        <Documentation>
          What the input stands for. Volume (default): a 3-D field, imaged as it is.
          Planar: a planar 2-D solution (triangles, quads, polygons or a structured 2-D
          grid, all in one plane) standing for a flow uniform over Span Length along the
          plane's normal; the rays run along that normal, so View Direction must be
          parallel to it (either sign). Each ray sees OPD = L (n - n0) at its point of the
          plane, deflection L grad n and Laplacian L lap n.
          Axisymmetric: a 2-D solution of the meridian plane (x along the axis, r &gt;= 0
          the distance from it, e.g. z = 0 with r = y as SU2 and Fluent write it) about the
          axis Axis Origin, Axis Direction, imaged exactly as the solid of revolution of
          its interpolant (linear on triangles in (x, r); quads split along the diagonal
          through their smallest vertex), for any View Direction not along the axis.
          Deflections and Laplacians: from the OPD image (Image Space) or from the point
          gradients of the 2-D mesh revolved with it (Field Space). 3-D cells, points off
          the plane or across the axis, an axis not in
          the data's plane and a view along the axis are refused with an error.
        </Documentation>
      </IntVectorProperty>

      <DoubleVectorProperty name="SpanLength" label="Span Length" command="SetSpanLength"
                            number_of_elements="1" default_values="1.0">
        <DoubleRangeDomain name="range" min="0" />
        <Documentation>
          Span L of the planar solution along its normal (data length unit), the depth of
          the flow the light crosses: OPD = L (n - n0). Must be positive.
        </Documentation>
        <Hints>
          <PropertyWidgetDecorator type="GenericDecorator" mode="visibility"
                                   property="SceneModel" value="1" />
        </Hints>
      </DoubleVectorProperty>

      <DoubleVectorProperty name="SymmetryPlanes" label="Symmetry Planes"
                            command="AddSymmetryPlane" clean_command="RemoveAllSymmetryPlanes"
                            repeat_command="1" number_of_elements_per_command="6"
                            number_of_elements="0">
        <DoubleRangeDomain name="range" />
        <Documentation>
          Symmetry planes of a half or quarter model (Volume scene model only): 0 to 3
          planes, each an origin (ox, oy, oz) and a normal (nx, ny, nz), world coordinates.
          The image is that of the data together with their mirror images across every
          combination of the planes (2^k instances), as if the whole object had been
          computed; the data are not copied. Points on a plane (within 1e-7 of the data's
          size) stay on it exactly, so the plane is never seen; derivatives see across it.
          Empty: no mirror images.
        </Documentation>
        <Hints>
          <PropertyWidgetDecorator type="GenericDecorator" mode="visibility"
                                   property="SceneModel" value="0" />
        </Hints>
      </DoubleVectorProperty>

      <IntVectorProperty name="PeriodicCopies" label="Periodic Copies" command="SetPeriodicCopies"
                         number_of_elements="1" default_values="1"
                         panel_visibility="advanced">
        <IntRangeDomain name="range" min="1" max="1024" />
        <Documentation>
          Number N of periodic sectors of the whole annulus the data are one of (Volume
          scene model only): the image is that of the data and their N - 1 copies turned by
          2 pi k / N about the axis (Axis Origin, Axis Direction), without copying the data.
          1 (default): off. Range 1 to 1024.
        </Documentation>
        <Hints>
          <PropertyWidgetDecorator type="GenericDecorator" mode="visibility"
                                   property="SceneModel" value="0" />
        </Hints>
      </IntVectorProperty>

      <DoubleVectorProperty name="AxisOrigin" label="Axis Origin" command="SetAxisOrigin"
                            number_of_elements="3" default_values="0 0 0">
        <DoubleRangeDomain name="range" />
        <Documentation>
          A point of the axis of Periodic Copies and of the Axisymmetric scene model
          (world coordinates). Default (0, 0, 0).
        </Documentation>
        <Hints>
          <PropertyWidgetDecorator type="CompositeDecorator">
            <Expression type="or">
              <Expression type="and">
                <PropertyWidgetDecorator type="GenericDecorator" mode="visibility"
                                         property="PeriodicCopies" value="1" inverse="1" />
                <PropertyWidgetDecorator type="GenericDecorator" mode="visibility"
                                         property="SceneModel" value="0" />
              </Expression>
              <PropertyWidgetDecorator type="GenericDecorator" mode="visibility"
                                       property="SceneModel" value="2" />
            </Expression>
          </PropertyWidgetDecorator>
        </Hints>
      </DoubleVectorProperty>

      <DoubleVectorProperty name="AxisDirection" label="Axis Direction" command="SetAxisDirection"
                            number_of_elements="3" default_values="1 0 0">
        <DoubleRangeDomain name="range" />
        <Documentation>
          Direction of the axis of Periodic Copies and of the Axisymmetric scene model
          (normalised by the filter; must not be zero). Default (1, 0, 0). The copies turn
          right-handed about it; an axisymmetric solution's x runs along it.
        </Documentation>
        <Hints>
          <PropertyWidgetDecorator type="CompositeDecorator">
            <Expression type="or">
              <Expression type="and">
                <PropertyWidgetDecorator type="GenericDecorator" mode="visibility"
                                         property="PeriodicCopies" value="1" inverse="1" />
                <PropertyWidgetDecorator type="GenericDecorator" mode="visibility"
                                         property="SceneModel" value="0" />
              </Expression>
              <PropertyWidgetDecorator type="GenericDecorator" mode="visibility"
                                       property="SceneModel" value="2" />
            </Expression>
          </PropertyWidgetDecorator>
        </Hints>
      </DoubleVectorProperty>

      <DoubleVectorProperty name="ViewDirection" label="View Direction" command="SetViewDirection"
                            number_of_elements="3" default_values="0 0 -1">
        <DoubleRangeDomain name="range" />
        <Documentation>
          Direction d the camera looks along (ParaView's camera direction of projection);
          rays are parallel to it. Need not be normalised; must be non-zero.
        </Documentation>
      </DoubleVectorProperty>

      <DoubleVectorProperty name="ViewUp" label="View Up" command="SetViewUp"
                            number_of_elements="3" default_values="0 1 0">
        <DoubleRangeDomain name="range" />
        <Documentation>
          Up direction of the image (its t axis), made orthogonal to the view direction.
          Must not be parallel to it.
        </Documentation>
      </DoubleVectorProperty>

      <IntVectorProperty name="UseInputCenter" label="Use Input Center"
                         command="SetUseInputCenter"
                         number_of_elements="1" default_values="1">
        <BooleanDomain name="bool" />
        <Documentation>
          Centre the image on the centre of the input's bounds (default). Setting Image
          Center turns this off.
        </Documentation>
      </IntVectorProperty>

      <DoubleVectorProperty name="ImageCenter" label="Image Center" command="SetImageCenter"
                            number_of_elements="3" default_values="0 0 0">
        <DoubleRangeDomain name="range" />
        <Documentation>
          Centre c of the image (world coordinates); image coordinates are s = (x - c).u,
          t = (x - c).v. Used when Use Input Center is off; setting a new value turns it off.
        </Documentation>
        <Hints>
          <PropertyWidgetDecorator type="GenericDecorator" mode="visibility"
                                   property="UseInputCenter" value="0" />
        </Hints>
      </DoubleVectorProperty>

      <DoubleVectorProperty name="ImageSize" label="Image Size" command="SetImageSize"
                            number_of_elements="2" default_values="0 0">
        <DoubleRangeDomain name="range" min="0 0" />
        <Documentation>
          Physical width and height (W, H) of the image, in the data's length unit.
          0 fits the projection of the input's bounding box.
        </Documentation>
      </DoubleVectorProperty>

      <IntVectorProperty name="Resolution" label="Resolution" command="SetResolution"
                         number_of_elements="2" default_values="512 512">
        <IntRangeDomain name="range" min="1 1" max="16384 16384" />
        <Documentation>
          Pixels (rays) across and up the image, each 1 to 16384; at most 2^26 rays in all
          (with supersampling).
        </Documentation>
      </IntVectorProperty>

      <DoubleVectorProperty name="GladstoneDaleConstant" label="Gladstone-Dale Constant"
                            command="SetGladstoneDaleConstant"
                            number_of_elements="1" default_values="2.26e-4">
        <DoubleRangeDomain name="range" />
        <Documentation>
          K of the gas in n - 1 = K rho, m^3/kg (air near 633 nm: 2.26e-4). It is K where no
          species are given, and defines the ambient index n0 = 1 + K rho0.
        </Documentation>
      </DoubleVectorProperty>

      <DoubleVectorProperty name="ReferenceDensity" label="Reference Density"
                            command="SetReferenceDensity"
                            number_of_elements="1" default_values="0">
        <DoubleRangeDomain name="range" />
        <Documentation>
          Ambient density rho0 of the undisturbed gas (same unit as the density array);
          the images show n - n0 with n0 = 1 + K rho0.
        </Documentation>
      </DoubleVectorProperty>

      <StringVectorProperty name="Species" label="Species"
                            command="AddSpecies" clean_command="RemoveAllSpecies"
                            repeat_command="1" number_of_elements_per_command="2"
                            element_types="2 1" number_of_elements="0"
                            panel_visibility="advanced">
        <Documentation>
          Gas mixture (eq. 2.8): pairs of a mass-fraction array a_i (same association as
          the density) and its Gladstone-Dale constant K_i in m^3/kg; then K = sum K_i a_i.
          Empty: a single gas of constant K.
        </Documentation>
      </StringVectorProperty>

      <DoubleVectorProperty name="Wavelength" label="Wavelength" command="SetWavelength"
                            number_of_elements="1" default_values="632.8e-9">
        <DoubleRangeDomain name="range" min="1e-12" />
        <Documentation>Wavelength lambda of the light, m (HeNe laser: 632.8e-9).</Documentation>
        <Hints>
          <PropertyWidgetDecorator type="GenericDecorator" mode="visibility"
                                   property="OpticalMode" value="2" />
        </Hints>
      </DoubleVectorProperty>

      <DoubleVectorProperty name="FringeTilt" label="Fringe Tilt" command="SetFringeTilt"
                            number_of_elements="1" default_values="0">
        <DoubleRangeDomain name="range" />
        <Documentation>
          Angle epsilon between the interferometer plates, rad. 0: infinite-fringe
          interferogram; otherwise reference fringes 2 epsilon s / lambda are added.
        </Documentation>
        <Hints>
          <PropertyWidgetDecorator type="GenericDecorator" mode="visibility"
                                   property="OpticalMode" value="2" />
        </Hints>
      </DoubleVectorProperty>

      <IntVectorProperty name="FringeOrientation" label="Fringe Orientation"
                         command="SetFringeOrientation"
                         number_of_elements="1" default_values="0">
        <EnumerationDomain name="enum">
          <Entry value="0" text="Vertical" />
          <Entry value="1" text="Horizontal" />
        </EnumerationDomain>
        <Documentation>
          Vertical reference fringes (2 epsilon s) or horizontal ones (2 epsilon t).
        </Documentation>
        <Hints>
          <PropertyWidgetDecorator type="GenericDecorator" mode="visibility"
                                   property="OpticalMode" value="2" />
        </Hints>
      </IntVectorProperty>

      <DoubleVectorProperty name="KnifeEdgeAngle" label="Knife-Edge Angle"
                            command="SetKnifeEdgeAngle"
                            number_of_elements="1" default_values="0">
        <DoubleRangeDomain name="range" min="-360" max="360" />
        <Documentation>
          Angle theta of the knife edge, degrees: 0 is a vertical edge (sensitive to d/ds),
          90 a horizontal one (d/dt); the image shows cos(theta) eps_s + sin(theta) eps_t.
        </Documentation>
        <Hints>
          <PropertyWidgetDecorator type="CompositeDecorator">
            <Expression type="and">
              <PropertyWidgetDecorator type="GenericDecorator" mode="visibility"
                                       property="OpticalMode" value="1" />
              <PropertyWidgetDecorator type="GenericDecorator" mode="visibility"
                                       property="SchlierenCutoff" value="2" inverse="1" />
            </Expression>
          </PropertyWidgetDecorator>
        </Hints>
      </DoubleVectorProperty>

      <DoubleVectorProperty name="ScreenDistance" label="Screen Distance"
                            command="SetScreenDistance"
                            number_of_elements="1" default_values="1.0">
        <DoubleRangeDomain name="range" min="0" />
        <Documentation>
          Distance L of the shadowgraph screen behind the object, m (physical scale:
          I/I0 = 1 - L lap OPD, valid while |L lap OPD| is small).
        </Documentation>
        <Hints>
          <PropertyWidgetDecorator type="CompositeDecorator">
            <Expression type="and">
              <PropertyWidgetDecorator type="GenericDecorator" mode="visibility"
                                       property="OpticalMode" value="0" />
              <Expression type="or">
                <PropertyWidgetDecorator type="GenericDecorator" mode="visibility"
                                         property="IntensityScale" value="1" />
                <PropertyWidgetDecorator type="GenericDecorator" mode="visibility"
                                         property="RayModel" value="1" />
              </Expression>
            </Expression>
          </PropertyWidgetDecorator>
        </Hints>
      </DoubleVectorProperty>

      <DoubleVectorProperty name="FocalLength" label="Focal Length" command="SetFocalLength"
                            number_of_elements="1" default_values="1.0">
        <DoubleRangeDomain name="range" min="0" />
        <Documentation>Focal length f of the schlieren head, m (the Physical scale's cutoffs
          and the colour filter, which shows the source image's displacement f tan(eps)).</Documentation>
        <Hints>
          <PropertyWidgetDecorator type="GenericDecorator" mode="visibility"
                                   property="OpticalMode" value="1" />
        </Hints>
      </DoubleVectorProperty>

      <DoubleVectorProperty name="SourceImageHeight" label="Source Image Height"
                            command="SetSourceImageHeight"
                            number_of_elements="1" default_values="2e-3">
        <DoubleRangeDomain name="range" min="0" />
        <Documentation>Height h of the light-source image at the knife edge, m (physical scale).</Documentation>
        <Hints>
          <PropertyWidgetDecorator type="CompositeDecorator">
            <Expression type="and">
              <PropertyWidgetDecorator type="GenericDecorator" mode="visibility"
                                       property="OpticalMode" value="1" />
              <PropertyWidgetDecorator type="GenericDecorator" mode="visibility"
                                       property="IntensityScale" value="1" />
              <PropertyWidgetDecorator type="GenericDecorator" mode="visibility"
                                       property="SchlierenCutoff" value="2" inverse="1" />
            </Expression>
          </PropertyWidgetDecorator>
        </Hints>
      </DoubleVectorProperty>

      <DoubleVectorProperty name="CutoffHeight" label="Cutoff Height" command="SetCutoffHeight"
                            number_of_elements="1" default_values="1e-3">
        <DoubleRangeDomain name="range" min="0" />
        <Documentation>
          Height a of the source image left uncut by the knife edge, m (physical scale;
          0 &lt; a &lt;= h). I/I0 = clamp(1 + f eps / a, 0, h / a).
        </Documentation>
        <Hints>
          <PropertyWidgetDecorator type="CompositeDecorator">
            <Expression type="and">
              <PropertyWidgetDecorator type="GenericDecorator" mode="visibility"
                                       property="OpticalMode" value="1" />
              <PropertyWidgetDecorator type="GenericDecorator" mode="visibility"
                                       property="IntensityScale" value="1" />
              <PropertyWidgetDecorator type="GenericDecorator" mode="visibility"
                                       property="SchlierenCutoff" value="0" />
            </Expression>
          </PropertyWidgetDecorator>
        </Hints>
      </DoubleVectorProperty>

      <IntVectorProperty name="SchlierenCutoff" label="Schlieren Cutoff"
                         command="SetSchlierenCutoff"
                         number_of_elements="1" default_values="0">
        <EnumerationDomain name="enum">
          <Entry value="0" text="Knife Edge" />
          <Entry value="1" text="Graded Filter" />
          <Entry value="2" text="Colour Filter" />
        </EnumerationDomain>
        <Documentation>
          What the cutoff plane holds. Knife Edge (default): I/I0 = clamp(1 + f eps / a, 0,
          h / a) (physical scale). Graded Filter: a transmission ramp of width Graded Filter
          Width across the cutoff plane at the knife-edge angle, the source image centred on
          it (physical scale; I/I0 = 1 + 2 f eps / r while the source image lies on the
          ramp). Colour Filter: a circular rainbow filter of radius Colour Filter Radius;
          the hue shows the direction of the deflection, the saturation its size (white:
          none): point array Colour (RGB), field data ColourLegend, Intensity the
          luminance, in both scales.
        </Documentation>
        <Hints>
          <PropertyWidgetDecorator type="GenericDecorator" mode="visibility"
                                   property="OpticalMode" value="1" />
        </Hints>
      </IntVectorProperty>

      <DoubleVectorProperty name="GradedFilterWidth" label="Graded Filter Width"
                            command="SetGradedFilterWidth"
                            number_of_elements="1" default_values="2e-3">
        <DoubleRangeDomain name="range" min="0" />
        <Documentation>Width r of the graded filter's transmission ramp, m (cutoff plane). &gt; 0.</Documentation>
        <Hints>
          <PropertyWidgetDecorator type="CompositeDecorator">
            <Expression type="and">
              <PropertyWidgetDecorator type="GenericDecorator" mode="visibility"
                                       property="OpticalMode" value="1" />
              <PropertyWidgetDecorator type="GenericDecorator" mode="visibility"
                                       property="IntensityScale" value="1" />
              <PropertyWidgetDecorator type="GenericDecorator" mode="visibility"
                                       property="SchlierenCutoff" value="1" />
            </Expression>
          </PropertyWidgetDecorator>
        </Hints>
      </DoubleVectorProperty>

      <DoubleVectorProperty name="ColourFilterRadius" label="Colour Filter Radius"
                            command="SetColourFilterRadius"
                            number_of_elements="1" default_values="1e-3">
        <DoubleRangeDomain name="range" min="0" />
        <Documentation>Radius R_f of the colour (rainbow) filter, m (cutoff plane): a deflection
          moving the source image by R_f or more shows fully saturated. &gt; 0.</Documentation>
        <Hints>
          <PropertyWidgetDecorator type="CompositeDecorator">
            <Expression type="and">
              <PropertyWidgetDecorator type="GenericDecorator" mode="visibility"
                                       property="OpticalMode" value="1" />
              <PropertyWidgetDecorator type="GenericDecorator" mode="visibility"
                                       property="SchlierenCutoff" value="2" />
            </Expression>
          </PropertyWidgetDecorator>
        </Hints>
      </DoubleVectorProperty>

      <DoubleVectorProperty name="BackgroundDistance" label="Background Distance"
                            command="SetBackgroundDistance"
                            number_of_elements="1" default_values="0.5">
        <DoubleRangeDomain name="range" min="0" />
        <Documentation>Distance Z_D from the image plane to the dotted background behind the
          flow, m. &gt; 0.</Documentation>
        <Hints>
          <PropertyWidgetDecorator type="GenericDecorator" mode="visibility"
                                   property="OpticalMode" value="4" />
        </Hints>
      </DoubleVectorProperty>

      <DoubleVectorProperty name="CameraDistance" label="Camera Distance"
                            command="SetCameraDistance"
                            number_of_elements="1" default_values="1.0">
        <DoubleRangeDomain name="range" min="0" />
        <Documentation>Distance Z_A from the camera (pinhole) to the image plane, m. &gt; 0. The
          background appears scaled by M = Z_A / (Z_A + Z_D), its dots displaced by
          -M Z_D tan(eps).</Documentation>
        <Hints>
          <PropertyWidgetDecorator type="GenericDecorator" mode="visibility"
                                   property="OpticalMode" value="4" />
        </Hints>
      </DoubleVectorProperty>

      <DoubleVectorProperty name="DotDiameter" label="Dot Diameter"
                            command="SetDotDiameter"
                            number_of_elements="1" default_values="0"
                            panel_visibility="advanced">
        <DoubleRangeDomain name="range" min="0" />
        <Documentation>1/e^2 diameter of the background's Gaussian dots, m on the background. 0
          (default): 2.5 pixels of the output image as the camera sees them.</Documentation>
        <Hints>
          <PropertyWidgetDecorator type="GenericDecorator" mode="visibility"
                                   property="OpticalMode" value="4" />
        </Hints>
      </DoubleVectorProperty>

      <DoubleVectorProperty name="DotDensity" label="Dot Density"
                            command="SetDotDensity"
                            number_of_elements="1" default_values="0"
                            panel_visibility="advanced">
        <DoubleRangeDomain name="range" min="0" />
        <Documentation>Dots per m^2 of the background. 0 (default): 4 / (pi D^2), half the
          background covered on average.</Documentation>
        <Hints>
          <PropertyWidgetDecorator type="GenericDecorator" mode="visibility"
                                   property="OpticalMode" value="4" />
        </Hints>
      </DoubleVectorProperty>

      <IntVectorProperty name="BackgroundSeed" label="Background Seed"
                         command="SetBackgroundSeed"
                         number_of_elements="1" default_values="1"
                         panel_visibility="advanced">
        <IntRangeDomain name="range" />
        <Documentation>Seed of the random dots: the pattern is a function of the seed and the
          position on the background only (the same for every view, image size and thread).</Documentation>
        <Hints>
          <PropertyWidgetDecorator type="GenericDecorator" mode="visibility"
                                   property="OpticalMode" value="4" />
        </Hints>
      </IntVectorProperty>

      <DoubleVectorProperty name="CameraFocalLength" label="Camera Focal Length"
                            command="SetCameraFocalLength"
                            number_of_elements="1" default_values="0.05"
                            panel_visibility="advanced">
        <DoubleRangeDomain name="range" min="0" />
        <Documentation>Focal length f of the BOS camera's lens, m (focused on the background):
          with Camera F Number N its aperture D = f / N blurs the flow over a disc of
          diameter D Z_D / (Z_A + Z_D) in the image plane. 0 &lt; f &lt; Z_A + Z_D.</Documentation>
        <Hints>
          <PropertyWidgetDecorator type="GenericDecorator" mode="visibility"
                                   property="OpticalMode" value="4" />
        </Hints>
      </DoubleVectorProperty>

      <DoubleVectorProperty name="CameraFNumber" label="Camera F Number"
                            command="SetCameraFNumber"
                            number_of_elements="1" default_values="0"
                            panel_visibility="advanced">
        <DoubleRangeDomain name="range" min="0" />
        <Documentation>F-number N of the BOS camera's lens. 0 (default): a pinhole, no blur.</Documentation>
        <Hints>
          <PropertyWidgetDecorator type="GenericDecorator" mode="visibility"
                                   property="OpticalMode" value="4" />
        </Hints>
      </DoubleVectorProperty>

      <StringVectorProperty name="BackgroundImageFile" label="Background Image File"
                            command="SetBackgroundImageFile"
                            number_of_elements="1">
        <FileListDomain name="files" />
        <Documentation>
          A picture as the BOS background instead of the random dots: an image file VTK
          reads (PNG, JPEG, TIFF, BMP, PNM). Empty (default): the random dots. Its pixels
          become a brightness in [0, 1] (RGB as the luminance 0.2126 R + 0.7152 G +
          0.0722 B; alpha ignored), spread over Background Image Size centred on the view
          axis, sampled bilinearly; outside the picture the background is black.
        </Documentation>
        <Hints>
          <FileChooser extensions="png jpg jpeg tif tiff bmp pnm pgm ppm"
                       file_description="Background images" />
          <PropertyWidgetDecorator type="GenericDecorator" mode="visibility"
                                   property="OpticalMode" value="4" />
        </Hints>
      </StringVectorProperty>

      <DoubleVectorProperty name="BackgroundImageSize" label="Background Image Size"
                            command="SetBackgroundImageSize"
                            number_of_elements="2" default_values="0 0"
                            panel_visibility="advanced">
        <DoubleRangeDomain name="range" min="0 0" />
        <Documentation>Width and height of the Background Image File's picture on the
          background, m, centred on the view axis. A 0 component is fitted to the other by
          the file's aspect ratio; 0 0 (default): as wide as the image seen at the
          background's distance, W (Z_A + Z_D) / Z_A.</Documentation>
        <Hints>
          <PropertyWidgetDecorator type="GenericDecorator" mode="visibility"
                                   property="OpticalMode" value="4" />
        </Hints>
      </DoubleVectorProperty>

      <IntVectorProperty name="IntegrationMethod" label="Integration Method"
                         command="SetIntegrationMethod"
                         number_of_elements="1" default_values="0"
                         panel_visibility="advanced">
        <EnumerationDomain name="enum">
          <Entry value="0" text="Exact" />
          <Entry value="1" text="Fixed Step" />
        </EnumerationDomain>
        <Documentation>
          Exact (default): the chord of every ray through every cell and the exact
          integral of the cell's interpolant over it (linear on tetrahedra for point data,
          constant for cell data). Fixed Step: the paper's method, samples of the
          interpolant every Step Size along each ray, summed by the trapezoid rule; less
          accurate for the same cost, kept for comparison with the paper.
        </Documentation>
        <Hints>
          <PropertyWidgetDecorator type="CompositeDecorator">
            <Expression type="and">
              <PropertyWidgetDecorator type="GenericDecorator" mode="visibility"
                                       property="SceneModel" value="2" inverse="1" />
              <PropertyWidgetDecorator type="GenericDecorator" mode="visibility"
                                       property="RayModel" value="0" />
            </Expression>
          </PropertyWidgetDecorator>
        </Hints>
      </IntVectorProperty>

      <DoubleVectorProperty name="ImageDerivativeScale" label="Image Derivative Scale"
                            command="SetImageDerivativeScale"
                            number_of_elements="1" default_values="0"
                            panel_visibility="advanced">
        <DoubleRangeDomain name="range" min="0" />
        <Documentation>
          Width (data length unit) over which Image Space differentiates the OPD image:
          central differences over +-(scale / pixel) pixels. 0 = automatic, the mean cell
          edge: with pixels finer than the cells, pixel-wide differences see the kinks of
          the piecewise-linear field instead of its derivative.
        </Documentation>
        <Hints>
          <PropertyWidgetDecorator type="CompositeDecorator">
            <Expression type="and">
              <PropertyWidgetDecorator type="GenericDecorator" mode="visibility"
                                       property="DerivativeMethod" value="0" />
              <PropertyWidgetDecorator type="GenericDecorator" mode="visibility"
                                       property="RayModel" value="0" />
              <Expression type="or">
                <PropertyWidgetDecorator type="GenericDecorator" mode="visibility"
                                         property="OpticalMode" value="0" />
                <PropertyWidgetDecorator type="GenericDecorator" mode="visibility"
                                         property="OpticalMode" value="1" />
                <PropertyWidgetDecorator type="GenericDecorator" mode="visibility"
                                         property="OpticalMode" value="4" />
              </Expression>
            </Expression>
          </PropertyWidgetDecorator>
        </Hints>
      </DoubleVectorProperty>

      <DoubleVectorProperty name="StepSize" label="Step Size" command="SetStepSize"
                            number_of_elements="1" default_values="0"
                            panel_visibility="advanced">
        <DoubleRangeDomain name="range" min="0" />
        <Documentation>
          Distance between samples along a ray for Fixed Step (data length unit). 0 =
          automatic: half the mean cell edge, 0.5 (V/N)^(1/3) for N cells in a bounding
          box of volume V.
        </Documentation>
        <Hints>
          <PropertyWidgetDecorator type="CompositeDecorator">
            <Expression type="and">
              <PropertyWidgetDecorator type="GenericDecorator" mode="visibility"
                                       property="IntegrationMethod" value="1" />
              <PropertyWidgetDecorator type="GenericDecorator" mode="visibility"
                                       property="SceneModel" value="2" inverse="1" />
              <PropertyWidgetDecorator type="GenericDecorator" mode="visibility"
                                       property="RayModel" value="0" />
            </Expression>
          </PropertyWidgetDecorator>
        </Hints>
      </DoubleVectorProperty>

      <IntVectorProperty name="Interpolation" label="Interpolation"
                         command="SetInterpolation"
                         number_of_elements="1" default_values="0">
        <EnumerationDomain name="enum">
          <Entry value="0" text="Linear" />
          <Entry value="1" text="Quadratic" />
        </EnumerationDomain>
        <Documentation>
          The field integrated inside each cell. Linear (default): the point values
          interpolated linearly on the cell's tetrahedra. Quadratic: a conforming
          piecewise-quadratic field built from the point values and their gradients,
          integrated exactly along every ray; it reproduces quadratic fields exactly, so
          smooth flows are imaged several times more accurately on the same grid, at the
          cost of the gradients and about four times the point values' memory. Shocks keep
          the linear field (no overshoot). Cell data is constant per cell and unaffected.
        </Documentation>
        <Hints>
          <PropertyWidgetDecorator type="CompositeDecorator">
            <Expression type="and">
              <PropertyWidgetDecorator type="GenericDecorator" mode="visibility"
                                       property="SceneModel" value="2" inverse="1" />
              <PropertyWidgetDecorator type="GenericDecorator" mode="visibility"
                                       property="RayModel" value="0" />
            </Expression>
          </PropertyWidgetDecorator>
        </Hints>
      </IntVectorProperty>

      <IntVectorProperty name="DerivativeMethod" label="Derivative Method"
                         command="SetDerivativeMethod"
                         number_of_elements="1" default_values="1"
                         panel_visibility="advanced">
        <EnumerationDomain name="enum">
          <Entry value="0" text="Image Space" />
          <Entry value="1" text="Field Space" />
        </EnumerationDomain>
        <Documentation>
          How deflection and Laplacian are obtained. Field Space (default, measured the more
          accurate): 3-D point gradients of n integrated along the rays, with ghost cells
          across block interfaces (Axisymmetric: the 2-D mesh's point gradients, revolved). Image Space: differences of the OPD image (cheaper; its
          second differences amplify the kinks of a piecewise-linear field when pixels are
          finer than the cells). Cell data always uses Image Space.
        </Documentation>
        <Hints>
          <PropertyWidgetDecorator type="CompositeDecorator">
            <Expression type="and">
              <PropertyWidgetDecorator type="GenericDecorator" mode="visibility"
                                       property="RayModel" value="0" />
              <Expression type="or">
                <PropertyWidgetDecorator type="GenericDecorator" mode="visibility"
                                         property="OpticalMode" value="0" />
                <PropertyWidgetDecorator type="GenericDecorator" mode="visibility"
                                         property="OpticalMode" value="1" />
                <PropertyWidgetDecorator type="GenericDecorator" mode="visibility"
                                         property="OpticalMode" value="4" />
              </Expression>
            </Expression>
          </PropertyWidgetDecorator>
        </Hints>
      </IntVectorProperty>

      <IntVectorProperty name="Supersampling" label="Supersampling" command="SetSupersampling"
                         number_of_elements="1" default_values="1"
                         panel_visibility="advanced">
        <IntRangeDomain name="range" min="1" max="16" />
        <Documentation>
          k: k x k rays per pixel, spread over its area and averaged (anti-aliasing, e.g.
          of fine fringes).
        </Documentation>
      </IntVectorProperty>

      <IntVectorProperty name="NumberOfRegions" label="Number Of Regions"
                         command="SetNumberOfRegions"
                         number_of_elements="1" default_values="0"
                         panel_visibility="advanced">
        <IntRangeDomain name="range" min="0" max="65536" />
        <Documentation>
          Image regions of equal work (the paper's voxel regions) that threads integrate;
          0 = automatic (8 per thread). The image does not depend on it.
        </Documentation>
      </IntVectorProperty>

      <IntVectorProperty name="ParallelStrategy" label="Parallel Strategy"
                         command="SetParallelStrategy"
                         number_of_elements="1" default_values="0"
                         panel_visibility="advanced">
        <EnumerationDomain name="enum">
          <Entry value="0" text="Auto" />
          <Entry value="1" text="Region Partition" />
          <Entry value="2" text="Sum Composite" />
        </EnumerationDomain>
        <Documentation>
          How MPI ranks (pvbatch or pvserver under mpirun) share the work; no effect on one
          process. Region Partition: the paper's method, the image cut into regions of
          equal work, one per rank, each cell sent to the owners of the regions it covers.
          Sum Composite: every rank images its own cells, the partial images are summed.
          Auto picks the cheaper one that is exact for the scene and records it in the
          field data, with the bytes communicated and the load balance.
        </Documentation>
        <Hints>
          <PropertyWidgetDecorator type="CompositeDecorator">
            <Expression type="and">
              <PropertyWidgetDecorator type="GenericDecorator" mode="visibility"
                                       property="SceneModel" value="2" inverse="1" />
              <PropertyWidgetDecorator type="GenericDecorator" mode="visibility"
                                       property="RayModel" value="0" />
            </Expression>
          </PropertyWidgetDecorator>
        </Hints>
      </IntVectorProperty>

      <IntVectorProperty name="OverlapRule" label="Overlap Rule"
                         command="SetOverlapRule"
                         number_of_elements="1" default_values="0">
        <EnumerationDomain name="enum">
          <Entry value="0" text="Finest Cell" />
          <Entry value="1" text="Block Order" />
          <Entry value="2" text="Count All" />
        </EnumerationDomain>
        <Documentation>
          Who contributes where valid cells of different blocks (overset grids, fringe
          regions) cover the same stretch of a ray. Finest Cell (default): the cell of
          smaller volume, the overset convention. Block Order: the block that comes first
          in the input. Count All: every cell counts, so overlaps are counted twice (for
          comparison). Partly covered cells are clipped exactly. Blanked cells (PLOT3D
          IBLANK 0 holes, AMR cells covered by finer levels) and duplicate ghost cells are
          never counted, whatever the rule; negative IBLANK (fringe points) is valid data.
          The field data counts the overlap stretches (NumberOfOverlapStretches). In the
          Axisymmetric scene model the rule decides per point of the meridian plane (the
          cell of smaller revolved volume, or the earlier block) and the losing 2-D cells are
          clipped to what the winners leave (NumberOfClippedTriangles).
        </Documentation>
        <Hints>
          <PropertyWidgetDecorator type="CompositeDecorator">
            <Expression type="or">
              <PropertyWidgetDecorator type="GenericDecorator" mode="visibility"
                                       property="SceneModel" value="2" />
              <PropertyWidgetDecorator type="GenericDecorator" mode="visibility"
                                       property="RayModel" value="0" />
            </Expression>
          </PropertyWidgetDecorator>
        </Hints>
      </IntVectorProperty>

      <IntVectorProperty name="ComputeOverlapLength" label="Compute Overlap Length"
                         command="SetComputeOverlapLength"
                         number_of_elements="1" default_values="0"
                         panel_visibility="advanced">
        <BooleanDomain name="bool" />
        <Documentation>
          Also output the array OverlapLength: the length of each pixel's ray (data length
          unit) that lies in more than one block, to see where grids overlap. Measured
          under every Overlap Rule.
        </Documentation>
        <Hints>
          <PropertyWidgetDecorator type="CompositeDecorator">
            <Expression type="and">
              <PropertyWidgetDecorator type="GenericDecorator" mode="visibility"
                                       property="SceneModel" value="2" inverse="1" />
              <PropertyWidgetDecorator type="GenericDecorator" mode="visibility"
                                       property="RayModel" value="0" />
            </Expression>
          </PropertyWidgetDecorator>
        </Hints>
      </IntVectorProperty>

      <IntVectorProperty name="CacheBetweenUpdates" label="Cache Between Updates"
                         command="SetCacheBetweenUpdates"
                         number_of_elements="1" default_values="1"
                         panel_visibility="advanced">
        <BooleanDomain name="bool" />
        <Documentation>
          Keep what does not depend on the view between updates (the ghost layers of
          field-space derivatives, the structured blocks' derivatives in world coordinates,
          every cell's quad diagonals, the overlap candidate search between blocks, a planar
          solution's extrusion, an axisymmetric solution's revolved triangles) and reuse it
          while the
          data are unchanged, so that a new view, resolution or optical setting costs less
          than the first image. It holds memory between updates: about the size of the
          structured input, plus 3 (schlieren) or 6 (shadowgraph) doubles per point and a
          byte per cell, and the arrays of point values, ray sums and images for the next
          update to write into. Off: nothing is kept; the images are the same.
        </Documentation>
      </IntVectorProperty>

      <PropertyGroup label="Optics">
        <Property name="DensityArray" />
        <Property name="OpticalMode" />
        <Property name="RayModel" />
        <Property name="IntensityScale" />
        <Property name="GladstoneDaleConstant" />
        <Property name="ReferenceDensity" />
        <Property name="Species" />
        <Property name="Wavelength" />
        <Property name="FringeTilt" />
        <Property name="FringeOrientation" />
        <Property name="KnifeEdgeAngle" />
        <Property name="ScreenDistance" />
        <Property name="FocalLength" />
        <Property name="SourceImageHeight" />
        <Property name="CutoffHeight" />
        <Property name="SchlierenCutoff" />
        <Property name="GradedFilterWidth" />
        <Property name="ColourFilterRadius" />
        <Property name="BackgroundDistance" />
        <Property name="CameraDistance" />
        <Property name="DotDiameter" />
        <Property name="DotDensity" />
        <Property name="BackgroundSeed" />
        <Property name="CameraFocalLength" />
        <Property name="CameraFNumber" />
        <Property name="BackgroundImageFile" />
        <Property name="BackgroundImageSize" />
      </PropertyGroup>
      <PropertyGroup label="View">
        <Property name="SceneModel" />
        <Property name="SpanLength" />
        <Property name="ViewDirection" />
        <Property name="ViewUp" />
        <Property name="UseInputCenter" />
        <Property name="ImageCenter" />
        <Property name="ImageSize" />
        <Property name="Resolution" />
      </PropertyGroup>
      <PropertyGroup label="Symmetry">
        <Property name="SymmetryPlanes" />
        <Property name="PeriodicCopies" />
        <Property name="AxisOrigin" />
        <Property name="AxisDirection" />
      </PropertyGroup>
      <PropertyGroup label="Accuracy">
        <Property name="Interpolation" />
        <Property name="IntegrationMethod" />
        <Property name="StepSize" />
        <Property name="ImageDerivativeScale" />
        <Property name="DerivativeMethod" />
        <Property name="Supersampling" />
        <Property name="NumberOfRegions" />
      </PropertyGroup>

      <PropertyGroup label="Overlaps">
        <Property name="OverlapRule" />
        <Property name="ComputeOverlapLength" />
      </PropertyGroup>

      <PropertyGroup label="Parallel">
        <Property name="ParallelStrategy" />
        <Property name="CacheBetweenUpdates" />
      </PropertyGroup>

      <Hints>
        <ShowInMenu category="Flow Imaging" />
        <!-- The image is a flat picture: Slice in render views (read by ParaView 5.11's
             vtkSMParaViewPipelineControllerWithRendering when it makes the display). -->
        <RepresentationType view="RenderView" type="Slice" />
      </Hints>
    </SourceProxy>
  </ProxyGroup>
</ServerManagerConfiguration>
