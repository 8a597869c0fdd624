<ServerManagerConfiguration>
  <ProxyGroup name="sources">
    <SourceProxy name="FlowImagingPhantom"
                 class="vtkFlowImagingPhantom"
                 label="Flow Imaging Phantom">
      <Documentation
        short_help="Closed-form density test objects (Gaussian, anisotropic Gaussian, uniform sphere) on image, curvilinear multiblock or tetrahedral grids."
        long_help="Produces a multiblock data set whose blocks carry the point array Density = BackgroundDensity + excess, for validating computational flow imaging against closed-form answers.">
        The excess is one of: Gaussian, Amplitude * exp(-|x - Center|^2 / Width^2);
        Anisotropic Gaussian, Amplitude * exp(-((x-cx)^2/Widths[0]^2 + (y-cy)^2/Widths[1]^2
        + (z-cz)^2/Widths[2]^2)); Uniform Sphere, Amplitude inside the sphere of radius Width
        about Center and 0 outside, sampled at the points.
        Grid kinds: Image Data, one uniform image over Bounds; Curvilinear Multiblock, the
        lattice of Dimensions points over Bounds, warped smoothly in its interior (the boundary
        stays the box) and split into Block Divisions structured-grid blocks whose interface
        points coincide exactly; Unstructured Tetrahedra, the same warped lattice with every
        hexahedron split into 6 positively oriented tetrahedra (Kuhn subdivision).
        In parallel each rank produces its own share of the cells: whole blocks for the
        curvilinear grid, slabs of cells for the single-block kinds.
      </Documentation>

      <IntVectorProperty name="ObjectType"
                         label="Object Type"
                         command="SetObjectType"
                         number_of_elements="1"
                         default_values="0">
        <EnumerationDomain name="enum">
          <Entry value="0" text="Gaussian" />
          <Entry value="1" text="Anisotropic Gaussian" />
          <Entry value="2" text="Uniform Sphere" />
        </EnumerationDomain>
        <Documentation>
          The test object. Gaussian: Amplitude * exp(-|x - Center|^2 / Width^2).
          Anisotropic Gaussian: the same with one width per axis (Widths).
          Uniform Sphere: Amplitude inside radius Width, 0 outside.
        </Documentation>
      </IntVectorProperty>

      <IntVectorProperty name="GridType"
                         label="Grid Type"
                         command="SetGridType"
                         number_of_elements="1"
                         default_values="1">
        <EnumerationDomain name="enum">
          <Entry value="0" text="Image Data" />
          <Entry value="1" text="Curvilinear Multiblock" />
          <Entry value="2" text="Unstructured Tetrahedra" />
        </EnumerationDomain>
        <Documentation>
          The grid the density is sampled on. Image Data: one uniform image. Curvilinear
          Multiblock: warped structured-grid blocks sharing their interface faces.
          Unstructured Tetrahedra: one unstructured grid of tetrahedra over the warped lattice.
        </Documentation>
      </IntVectorProperty>

      <DoubleVectorProperty name="Bounds"
                            label="Bounds"
                            command="SetBounds"
                            number_of_elements="6"
                            default_values="-1 1 -1 1 -1 1">
        <DoubleRangeDomain name="range" />
        <Documentation>
          The box covered by the grid: xmin, xmax, ymin, ymax, zmin, zmax, in the length unit of
          the data (each max greater than its min). The output's bounds equal this box exactly.
        </Documentation>
      </DoubleVectorProperty>

      <IntVectorProperty name="Dimensions"
                         label="Dimensions"
                         command="SetDimensions"
                         number_of_elements="3"
                         default_values="80 80 80">
        <IntRangeDomain name="range" min="2 2 2" />
        <Documentation>
          Number of points along x, y and z over the whole domain (interface points of blocks
          counted once). Each at least 2; at most 2^31 points in all.
        </Documentation>
      </IntVectorProperty>

      <IntVectorProperty name="BlockDivisions"
                         label="Block Divisions"
                         command="SetBlockDivisions"
                         number_of_elements="3"
                         default_values="2 2 1"
                         panel_visibility="advanced">
        <IntRangeDomain name="range" min="1 1 1" />
        <Documentation>
          Number of structured-grid blocks along x, y and z for the Curvilinear Multiblock grid.
          Each is limited to the number of cells along that axis.
        </Documentation>
        <Hints>
          <PropertyWidgetDecorator type="GenericDecorator"
                                   mode="visibility"
                                   property="GridType"
                                   value="1" />
        </Hints>
      </IntVectorProperty>

      <DoubleVectorProperty name="WarpAmplitude"
                            label="Warp Amplitude"
                            command="SetWarpAmplitude"
                            number_of_elements="1"
                            default_values="0.08"
                            panel_visibility="advanced">
        <DoubleRangeDomain name="range" min="0" max="0.5" />
        <Documentation>
          Amplitude of the smooth interior warp of the lattice, as a fraction of the half edge
          length. 0 gives the plain lattice. All cells stay positively oriented up to about 0.3;
          the warp folds at about 0.32. Not used for Image Data.
        </Documentation>
        <Hints>
          <PropertyWidgetDecorator type="GenericDecorator"
                                   mode="visibility"
                                   property="GridType"
                                   value="0"
                                   inverse="1" />
        </Hints>
      </DoubleVectorProperty>

      <DoubleVectorProperty name="Amplitude"
                            label="Amplitude"
                            command="SetAmplitude"
                            number_of_elements="1"
                            default_values="0.5">
        <DoubleRangeDomain name="range" />
        <Documentation>
          Peak density excess of the object, in the density unit (negative for a deficit).
        </Documentation>
      </DoubleVectorProperty>

      <DoubleVectorProperty name="BackgroundDensity"
                            label="Background Density"
                            command="SetBackgroundDensity"
                            number_of_elements="1"
                            default_values="1.0">
        <DoubleRangeDomain name="range" />
        <Documentation>
          Density away from the object, in the density unit.
        </Documentation>
      </DoubleVectorProperty>

      <DoubleVectorProperty name="Center"
                            label="Center"
                            command="SetCenter"
                            number_of_elements="3"
                            default_values="0 0 0">
        <DoubleRangeDomain name="range" />
        <Documentation>
          Centre of the object, in the length unit of Bounds.
        </Documentation>
      </DoubleVectorProperty>

      <DoubleVectorProperty name="Width"
                            label="Width"
                            command="SetWidth"
                            number_of_elements="1"
                            default_values="0.3">
        <DoubleRangeDomain name="range" min="0" />
        <Documentation>
          Gaussian width sigma (Gaussian) or sphere radius (Uniform Sphere), in the length unit
          of Bounds. Must be greater than 0.
        </Documentation>
        <Hints>
          <PropertyWidgetDecorator type="GenericDecorator"
                                   mode="visibility"
                                   property="ObjectType"
                                   value="1"
                                   inverse="1" />
        </Hints>
      </DoubleVectorProperty>

      <DoubleVectorProperty name="Widths"
                            label="Widths"
                            command="SetWidths"
                            number_of_elements="3"
                            default_values="0.3 0.2 0.15">
        <DoubleRangeDomain name="range" min="0 0 0" />
        <Documentation>
          Widths sigma_x, sigma_y, sigma_z of the Anisotropic Gaussian, in the length unit of
          Bounds. Each must be greater than 0.
        </Documentation>
        <Hints>
          <PropertyWidgetDecorator type="GenericDecorator"
                                   mode="visibility"
                                   property="ObjectType"
                                   value="1" />
        </Hints>
      </DoubleVectorProperty>

      <Hints>
        <ShowInMenu category="Flow Imaging" />
      </Hints>
    </SourceProxy>
  </ProxyGroup>
</ServerManagerConfiguration>
