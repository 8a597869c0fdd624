<ServerManagerConfiguration>
  <ProxyGroup name="sources">
    <SourceProxy name="FlowImagingPhantom"
                 class="vtkFlowImagingPhantom"
                 label="Flow Imaging Phantom">
      <Documentation
        short_help="Closed-form density test objects (Gaussian, anisotropic Gaussian, uniform sphere, sphere in a hypersonic stream with its bow shock, spherical shell) on image, curvilinear multiblock, tetrahedral, overset-box or Yin-Yang grids, or planar 2-D grids."
        long_help="Produces a multiblock data set whose blocks carry the point array Density = BackgroundDensity + excess, for validating computational flow imaging against closed-form answers.">
        The excess is one of: Gaussian, Amplitude * exp(-|x - Center|^2 / Width^2);
        Anisotropic Gaussian, Amplitude * exp(-((x-cx)^2/Widths[0]^2 + (y-cy)^2/Widths[1]^2
        + (z-cz)^2/Widths[2]^2)); Uniform Sphere, Amplitude inside the sphere of radius Width
        about Center and 0 outside, sampled at the points; Hypersonic Sphere, a sphere of
        radius Width about Center in a stream of Mach Number along Flow Direction, with its
        bow shock placed by Billig's correlations and Rankine-Hugoniot jump densities
        (Background Density is the free-stream density); Spherical Shell,
        Amplitude * w^2 with w = 4 (r_o^2 - r^2)(r^2 - r_i^2) / (r_o^2 - r_i^2)^2 between the
        Shell Radii r_i and r_o about Center, 0 elsewhere.
        Grid kinds: Image Data, one uniform image over Bounds; Curvilinear Multiblock, the
        lattice of Dimensions points over Bounds, warped smoothly in its interior (the boundary
        stays the box) and split into Block Divisions structured-grid blocks whose interface
        points coincide exactly; Unstructured Tetrahedra, the same warped lattice with every
        hexahedron split into 6 positively oriented tetrahedra (Kuhn subdivision); Overset
        Boxes, a warped fine box over Fine Box Bounds overlapping a warped coarse box over
        Bounds, two structured-grid blocks; Overset Boxes (Blanked), the same with the coarse
        box blanked over the fine box as a PLOT3D file would be (IBlank point array, hidden
        cells in vtkGhostType), leaving a fringe of overlapping cells; Yin-Yang Shell, the two
        overlapping Yin and Yang patches of a spherical shell between the Shell Radii.
        In parallel each rank produces its own share of the cells: whole blocks for the
        curvilinear, overset and Yin-Yang grids, slabs of cells for the single-block kinds.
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
          <Entry value="3" text="Hypersonic Sphere" />
          <Entry value="4" text="Spherical Shell" />
          <Entry value="5" text="Luneburg Lens" />
          <Entry value="6" text="Linear Gradient" />
        </EnumerationDomain>
        <Documentation>
          The test object. Gaussian: Amplitude * exp(-|x - Center|^2 / Width^2).
          Anisotropic Gaussian: the same with one width per axis (Widths).
          Uniform Sphere: Amplitude inside radius Width, 0 outside.
          Hypersonic Sphere: a sphere of radius R = Width about Center in a uniform stream of
          Mach number M along Flow Direction, density rho_inf = Background Density. Billig's
          bow shock: stand-off Delta = 0.143 R exp(3.24/M^2), vertex radius of curvature
          Rc = 1.143 R exp(0.54/(M-1)^1.2), shape x = R + Delta - Rc cot^2(beta)
          [sqrt(1 + y^2 tan^2(beta)/Rc^2) - 1], beta = asin(1/M), with x the distance upstream
          of the centre along -Flow Direction and y the distance from the axis. Upstream of the
          shock and inside the body (not imaged as opaque) the density is rho_inf; behind the
          shock it is rho_inf times the oblique-shock Rankine-Hugoniot ratio
          (gamma+1) Mn^2 / ((gamma-1) Mn^2 + 2) of the shock point at the same distance y from
          the axis (Mn = M sin of the local shock angle): the normal-shock value on the axis,
          tending to 1 far from it.
          Spherical Shell: Amplitude * w^2, w = 4 (r_o^2 - r^2)(r^2 - r_i^2) / (r_o^2 - r_i^2)^2
          for r_i &lt;= r &lt;= r_o (r the distance from Center, r_i and r_o the Shell Radii),
          0 elsewhere: the peak excess Amplitude at r^2 = (r_i^2 + r_o^2)/2, the excess and its
          gradient 0 at both radii; its line integrals are polynomials in the distance along
          the ray.
          Luneburg Lens: Amplitude (sqrt(2 - r^2/R^2) - 1) / (sqrt(2) - 1) for r &lt; R = Width,
          0 outside: with Background Density 0, the filter's Reference Density 0 and
          K Amplitude = sqrt(2) - 1, the index sqrt(2 - r^2/R^2) that focuses a parallel beam
          on the far side of the sphere (for refracted rays).
          Linear Gradient: Amplitude ((x - Center) . f) / Width, f the unit Flow Direction: a
          uniform gradient, reproduced exactly by every cell's linear interpolant.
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
          <Entry value="3" text="Overset Boxes" />
          <Entry value="4" text="Overset Boxes (Blanked)" />
          <Entry value="5" text="Yin-Yang Shell" />
          <Entry value="6" text="Planar Quads" />
          <Entry value="7" text="Planar Triangles" />
          <Entry value="8" text="Axisymmetric Quads" />
          <Entry value="9" text="Axisymmetric Triangles" />
        </EnumerationDomain>
        <Documentation>
          The grid the density is sampled on. Image Data: one uniform image. Curvilinear
          Multiblock: warped structured-grid blocks sharing their interface faces.
          Unstructured Tetrahedra: one unstructured grid of tetrahedra over the warped lattice.
          Overset Boxes: two overlapping structured-grid blocks, "Fine Box" (Dimensions points
          over Fine Box Bounds, warped within that box, its faces planar) and "Coarse Box"
          (Dimensions points over Bounds, warped); both carry the density everywhere, and the
          fine box faces cut through coarse cells. Overset Boxes (Blanked): the same, plus the
          point array IBlank (0 at the coarse points strictly inside Fine Box Bounds shrunk by
          1.5 coarse spacings on each side, 1 elsewhere and on the fine box) and the cell array
          vtkGhostType (coarse cells with a hole vertex hidden), leaving a fringe of valid coarse
          cells over the fine box. Yin-Yang Shell: two structured-grid patches, "Yin"
          (longitude within 3 pi/4 + 0.1 rad, latitude within pi/4 + 0.1 rad, radius between
          the Shell Radii about Center; Dimensions points along longitude, latitude and radius)
          and "Yang", Yin mapped by (x, y, z) to (-x, z, y); the 0.1 rad margin makes the
          patches overlap everywhere. Bounds, Warp Amplitude and Block Divisions are not used for
          the Yin-Yang Shell.
          Planar Quads and Planar Triangles: a planar 2-D mesh in the plane z = 0 for the
          imaging filter's Scene Model Planar: the unwarped lattice of Dimensions[0] x
          Dimensions[1] points over the x and y Bounds, as one structured grid of quads or
          one unstructured grid of triangles (each quad cut along its (i, j)-(i+1, j+1)
          diagonal); the object is evaluated in that plane (with Center z = 0: the 2-D
          Gaussian, or the uniform disc of the Uniform Sphere). The z Bounds, Dimensions[2],
          Warp Amplitude and Block Divisions are not used.
          Axisymmetric Quads and Axisymmetric Triangles: the same meshes over the meridian
          half-plane of the x axis for Scene Model Axisymmetric: x in the x Bounds, r = y
          from max(ymin, 0) to ymax. With Center on the x axis the Gaussian, Uniform Sphere
          and Spherical Shell revolve into the 3-D objects, whose closed forms hold.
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
          the data (each max greater than its min). The output's bounds equal this box exactly
          (the coarse box of the overset kinds). Not used for the Yin-Yang Shell.
        </Documentation>
        <Hints>
          <PropertyWidgetDecorator type="GenericDecorator"
                                   mode="visibility"
                                   property="GridType"
                                   value="5"
                                   inverse="1" />
        </Hints>
      </DoubleVectorProperty>

      <DoubleVectorProperty name="FineBoxBounds"
                            label="Fine Box Bounds"
                            command="SetFineBoxBounds"
                            number_of_elements="6"
                            default_values="-0.45 0.45 -0.45 0.45 -0.45 0.45">
        <DoubleRangeDomain name="range" />
        <Documentation>
          The fine box of the overset grid kinds: xmin, xmax, ymin, ymax, zmin, zmax, in the
          length unit of Bounds. Each max greater than its min, and the box strictly inside
          Bounds on every axis. The fine box has Dimensions points like the coarse one, so the
          smaller spacing.
        </Documentation>
        <Hints>
          <PropertyWidgetDecorator type="GenericDecorator"
                                   mode="visibility"
                                   property="GridType"
                                   values="3 4" />
        </Hints>
      </DoubleVectorProperty>

      <IntVectorProperty name="Dimensions"
                         label="Dimensions"
                         command="SetDimensions"
                         number_of_elements="3"
                         default_values="80 80 80">
        <IntRangeDomain name="range" min="2 2 2" />
        <Documentation>
          Number of points along x, y and z over the whole domain (interface points of blocks
          counted once); for the overset kinds the points of each box, for the Yin-Yang Shell
          the points of each patch along longitude, latitude and radius. Each at least 2; at
          most 2^31 points in all (per block).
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
          the warp folds at about 0.32. Each overset box is warped within itself. Not used for
          Image Data and the Yin-Yang Shell.
        </Documentation>
        <Hints>
          <PropertyWidgetDecorator type="GenericDecorator"
                                   mode="visibility"
                                   property="GridType"
                                   values="0 5"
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
          Not used for the Hypersonic Sphere.
        </Documentation>
        <Hints>
          <PropertyWidgetDecorator type="GenericDecorator"
                                   mode="visibility"
                                   property="ObjectType"
                                   value="3"
                                   inverse="1" />
        </Hints>
      </DoubleVectorProperty>

      <DoubleVectorProperty name="BackgroundDensity"
                            label="Background Density"
                            command="SetBackgroundDensity"
                            number_of_elements="1"
                            default_values="1.0">
        <DoubleRangeDomain name="range" />
        <Documentation>
          Density away from the object, in the density unit. For the Hypersonic Sphere, the
          free-stream density rho_inf (upstream of the shock and inside the body), which must
          be greater than 0.
        </Documentation>
      </DoubleVectorProperty>

      <DoubleVectorProperty name="Center"
                            label="Center"
                            command="SetCenter"
                            number_of_elements="3"
                            default_values="0 0 0">
        <DoubleRangeDomain name="range" />
        <Documentation>
          Centre of the object (the sphere centre for the Hypersonic Sphere) and of the Yin-Yang
          Shell grid, in the length unit of Bounds.
        </Documentation>
      </DoubleVectorProperty>

      <DoubleVectorProperty name="Width"
                            label="Width"
                            command="SetWidth"
                            number_of_elements="1"
                            default_values="0.3">
        <DoubleRangeDomain name="range" min="0" />
        <Documentation>
          Gaussian width sigma (Gaussian), sphere radius (Uniform Sphere, Hypersonic Sphere),
          lens radius R (Luneburg Lens) or the length over which the Linear Gradient's excess
          grows by Amplitude, in the length unit of Bounds. Must be greater than 0. Not used
          for the Anisotropic Gaussian and the Spherical Shell.
        </Documentation>
        <Hints>
          <PropertyWidgetDecorator type="GenericDecorator"
                                   mode="visibility"
                                   property="ObjectType"
                                   values="1 4"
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

      <DoubleVectorProperty name="ShellRadii"
                            label="Shell Radii"
                            command="SetShellRadii"
                            number_of_elements="2"
                            default_values="0.5 1.0">
        <DoubleRangeDomain name="range" min="0 0" />
        <Documentation>
          Inner and outer radius r_i, r_o about Center of the Spherical Shell object and of the
          Yin-Yang Shell grid, in the length unit of Bounds. Finite, with
          0 &lt;= r_i &lt; r_o.
        </Documentation>
        <Hints>
          <PropertyWidgetDecorator type="CompositeDecorator">
            <Expression type="or">
              <PropertyWidgetDecorator type="GenericDecorator"
                                       mode="visibility"
                                       property="ObjectType"
                                       value="4" />
              <PropertyWidgetDecorator type="GenericDecorator"
                                       mode="visibility"
                                       property="GridType"
                                       value="5" />
            </Expression>
          </PropertyWidgetDecorator>
        </Hints>
      </DoubleVectorProperty>

      <DoubleVectorProperty name="MachNumber"
                            label="Mach Number"
                            command="SetMachNumber"
                            number_of_elements="1"
                            default_values="15">
        <DoubleRangeDomain name="range" min="1" />
        <Documentation>
          Free-stream Mach number M of the Hypersonic Sphere. Must be greater than 1. It sets
          Billig's shock stand-off and shape and the Rankine-Hugoniot density jumps.
        </Documentation>
        <Hints>
          <PropertyWidgetDecorator type="GenericDecorator"
                                   mode="visibility"
                                   property="ObjectType"
                                   value="3" />
        </Hints>
      </DoubleVectorProperty>

      <DoubleVectorProperty name="SpecificHeatRatio"
                            label="Specific Heat Ratio"
                            command="SetSpecificHeatRatio"
                            number_of_elements="1"
                            default_values="1.4">
        <DoubleRangeDomain name="range" min="1" max="1.6666666666666667" />
        <Documentation>
          Ratio of specific heats gamma of the gas, in (1, 5/3], for the Rankine-Hugoniot
          density jumps of the Hypersonic Sphere (Billig's shock shape, fitted to air, does not
          depend on it).
        </Documentation>
        <Hints>
          <PropertyWidgetDecorator type="GenericDecorator"
                                   mode="visibility"
                                   property="ObjectType"
                                   value="3" />
        </Hints>
      </DoubleVectorProperty>

      <DoubleVectorProperty name="FlowDirection"
                            label="Flow Direction"
                            command="SetFlowDirection"
                            number_of_elements="3"
                            default_values="1 0 0">
        <DoubleRangeDomain name="range" />
        <Documentation>
          Direction of the free-stream velocity of the Hypersonic Sphere, or of the Linear
          Gradient's gradient (normalised; must be non-zero). The bow shock stands upstream
          of the sphere, its vertex at Center - (Width + Delta) * Flow Direction.
        </Documentation>
        <Hints>
          <PropertyWidgetDecorator type="GenericDecorator"
                                   mode="visibility"
                                   property="ObjectType"
                                   values="3 6" />
        </Hints>
      </DoubleVectorProperty>

      <Hints>
        <ShowInMenu category="Flow Imaging" />
      </Hints>
    </SourceProxy>
  </ProxyGroup>
</ServerManagerConfiguration>
