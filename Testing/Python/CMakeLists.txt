# pvbatch tests: the plugin driven through paraview.simple, as users do
# (flowimaging_pvbatch comes from Testing/CMakeLists.txt).

# The plugin is found by name through the plugin list the build writes (not auto-loaded).
set(flowimaging_plugins_file "${CMAKE_BINARY_DIR}/lib/paraview-plugins/flowimaging.plugins.xml")

# MPI tests run pvbatch --sym under mpiexec (RANKS > 1); PROCESSORS tells ctest how many
# cores the test keeps busy.
find_program(flowimaging_mpiexec NAMES mpiexec mpirun REQUIRED)

function (flowimaging_add_pvbatch_test name script)
  cmake_parse_arguments(arg "" "TIMEOUT;RANKS;PROCESSORS" "ARGS" ${ARGN})
  if (NOT arg_TIMEOUT)
    set(arg_TIMEOUT 300)
  endif ()
  set(command "${flowimaging_pvbatch}" "${CMAKE_CURRENT_SOURCE_DIR}/${script}" ${arg_ARGS})
  if (arg_RANKS)
    set(command "${flowimaging_mpiexec}" --allow-run-as-root --oversubscribe -np ${arg_RANKS}
      "${flowimaging_pvbatch}" --sym "${CMAKE_CURRENT_SOURCE_DIR}/${script}" ${arg_ARGS})
  endif ()
  add_test(NAME "python.${name}" COMMAND ${command}
    WORKING_DIRECTORY "${CMAKE_CURRENT_BINARY_DIR}")
  if (arg_PROCESSORS)
    set_tests_properties("python.${name}" PROPERTIES PROCESSORS ${arg_PROCESSORS})
  endif ()
  set_tests_properties("python.${name}" PROPERTIES
    TIMEOUT "${arg_TIMEOUT}"
    ENVIRONMENT "PV_PLUGIN_CONFIG_FILE=${flowimaging_plugins_file};PYTHONPATH=${CMAKE_CURRENT_SOURCE_DIR};FLOWIMAGING_DATA=${PROJECT_SOURCE_DIR}/Testing/Data;FLOWIMAGING_TEST_OUTPUT=${CMAKE_CURRENT_BINARY_DIR}"
    # A Python exception or a crash fails the test whatever the exit code.
    FAIL_REGULAR_EXPRESSION "Traceback|Segmentation fault")
endfunction ()

# NAME.Ranks1 writes the reference images of SCRIPT (a ctest fixture) that NAME.Ranks2 to
# NAME.Ranks<MAX_RANKS> compare against under MPI: the same image on every number of ranks.
function (flowimaging_add_rank_tests name script max_ranks)
  set(reference "${CMAKE_CURRENT_BINARY_DIR}/${name}-reference")
  flowimaging_add_pvbatch_test(${name}.Ranks1 ${script} ARGS --write "${reference}")
  set_tests_properties(python.${name}.Ranks1 PROPERTIES FIXTURES_SETUP ${name}_reference)
  foreach (ranks RANGE 2 ${max_ranks})
    flowimaging_add_pvbatch_test(${name}.Ranks${ranks} ${script} RANKS ${ranks}
      ARGS --compare "${reference}")
    set_tests_properties(python.${name}.Ranks${ranks} PROPERTIES
      FIXTURES_REQUIRED ${name}_reference)
  endforeach ()
endfunction ()

flowimaging_add_pvbatch_test(PluginAndProperties test_plugin_and_properties.py)
flowimaging_add_pvbatch_test(ClosedForm test_closed_form.py TIMEOUT 600)
flowimaging_add_pvbatch_test(BluntFinConservation test_blunt_fin_conservation.py)
flowimaging_add_pvbatch_test(BadInput test_bad_input.py)
flowimaging_add_pvbatch_test(CGNSCellData test_cgns_cell_data.py)
flowimaging_add_pvbatch_test(GenericCells test_generic_cells.py)
flowimaging_add_pvbatch_test(ModelValidity test_model_validity.py)
flowimaging_add_pvbatch_test(PythonHelpers test_python_helpers.py)
flowimaging_add_pvbatch_test(RepeatedUpdates test_repeated_updates.py)
flowimaging_add_pvbatch_test(Refraction test_refraction.py)
flowimaging_add_pvbatch_test(BallLensCaustic test_ball_lens.py)
flowimaging_add_pvbatch_test(SchlierenCutoffs test_schlieren_cutoffs.py)
flowimaging_add_pvbatch_test(BOSImageFile test_bos_image_file.py)
flowimaging_add_pvbatch_test(PanelVisibility test_panel_visibility.py)

# MPI: the same images on 1, 2, 3 and 4 ranks.
flowimaging_add_rank_tests(Parallel test_parallel.py 4)
# RayModel Refracted: every rank's cells traced on rank 0, the same image on 1 to 4 ranks.
flowimaging_add_rank_tests(RefractionParallel test_refraction_parallel.py 4)

# SceneModel Planar: the same image on 1 to 4 ranks.
flowimaging_add_pvbatch_test(Planar test_planar.py)
flowimaging_add_pvbatch_test(QuadraticInterpolant test_quadratic.py)
flowimaging_add_rank_tests(PlanarParallel test_planar_parallel.py 4)

# SceneModel Axisymmetric: closed forms, a revolved 3-D mesh, refusals, field-space
# derivatives, overlapping pieces counted once; the same image on 1 to 4 ranks.
flowimaging_add_pvbatch_test(Axisymmetric test_axisymmetric.py)
flowimaging_add_pvbatch_test(AxisymmetricFieldSpace test_axisymmetric_field_space.py)
flowimaging_add_pvbatch_test(AxisymmetricOverlaps test_axisymmetric_overlaps.py)
# A real axisymmetric solution (OpenFOAM's Ladenburg jet) in every mode, against chords
# and closed forms computed in the test.
flowimaging_add_pvbatch_test(LadenburgJet test_ladenburg_jet.py)
flowimaging_add_rank_tests(AxisymmetricParallel test_axisymmetric_parallel.py 4)

# Symmetry planes and periodic copies: the whole object's image, and the same image on
# 1 to 3 ranks.
flowimaging_add_pvbatch_test(Symmetry test_symmetry.py)
flowimaging_add_rank_tests(SymmetryParallel test_symmetry_parallel.py 3)

# Updates that reuse the ghost layers of the last one agree on it over the ranks.
flowimaging_add_pvbatch_test(RepeatedUpdates.Ranks3 test_repeated_updates.py RANKS 3)

# A real client-server session: the script starts pvserver under mpiexec -np 2 on localhost
# (its own process group, killed at the end), connects as a pvpython client, loads the plugin
# on both sides and compares the fetched images with a builtin session's.
if (TARGET ParaView::pvpython AND TARGET ParaView::pvserver)
  set(flowimaging_pvpython "$<TARGET_FILE:ParaView::pvpython>")
  set(flowimaging_pvserver "$<TARGET_FILE:ParaView::pvserver>")
else ()
  find_program(flowimaging_pvpython pvpython)
  find_program(flowimaging_pvserver pvserver)
endif ()
if (MPIEXEC_EXECUTABLE)
  set(flowimaging_mpiexec "${MPIEXEC_EXECUTABLE}")
else ()
  find_program(flowimaging_mpiexec NAMES mpiexec mpirun)
endif ()
if (flowimaging_pvpython AND flowimaging_pvserver AND flowimaging_mpiexec)
  add_test(NAME "python.ClientServer"
    COMMAND "${flowimaging_pvpython}" "${CMAKE_CURRENT_SOURCE_DIR}/test_client_server.py"
    WORKING_DIRECTORY "${CMAKE_CURRENT_BINARY_DIR}")
  set_tests_properties("python.ClientServer" PROPERTIES
    TIMEOUT 240
    ENVIRONMENT "PV_PLUGIN_CONFIG_FILE=${flowimaging_plugins_file};PYTHONPATH=${CMAKE_CURRENT_SOURCE_DIR};FLOWIMAGING_DATA=${PROJECT_SOURCE_DIR}/Testing/Data;FLOWIMAGING_TEST_OUTPUT=${CMAKE_CURRENT_BINARY_DIR};PVSERVER=${flowimaging_pvserver};MPIEXEC=${flowimaging_mpiexec};FLOWIMAGING_PLUGIN=$<TARGET_FILE:FlowImaging>"
    FAIL_REGULAR_EXPRESSION "Traceback|Segmentation fault"
    # Ports and MPI ranks: not beside other MPI tests.
    RUN_SERIAL TRUE)
else ()
  message(STATUS "python.ClientServer not added: pvpython, pvserver or mpiexec not found")
endif ()
flowimaging_add_pvbatch_test(ReaderRecipes test_reader_recipes.py)
flowimaging_add_pvbatch_test(HypersonicPhantom test_hypersonic_phantom.py)

# The command-line batch tool Plugin/flowimaging_render.py, run as users run it: pvbatch
# subprocesses, one of them under mpiexec -np 2 --sym (hence 2 processors).
flowimaging_add_pvbatch_test(BatchTool test_batch_tool.py
  ARGS --tool "${PROJECT_SOURCE_DIR}/Plugin/flowimaging_render.py"
       --plugin "$<TARGET_FILE:FlowImaging>"
       --mpiexec "${flowimaging_mpiexec}"
  TIMEOUT 240)
set_tests_properties(python.BatchTool PROPERTIES PROCESSORS 2)
flowimaging_add_pvbatch_test(Extremes test_extremes.py)
flowimaging_add_pvbatch_test(FixedStep test_fixed_step.py)
flowimaging_add_pvbatch_test(OversetPhantoms test_overset_phantoms.py)

# Overlapping grids counted once, on real data: PLOT3D blocks sharing a face
# against the same grid as one block, PLOT3D with IBLANK, Enzo AMR with covered cells;
# serially and on 3 ranks, both held against expected values computed serially on rank 0.
flowimaging_add_pvbatch_test(OverlapData.Ranks1 test_overlap_data.py TIMEOUT 180)
flowimaging_add_pvbatch_test(OverlapData.Ranks3 test_overlap_data.py
  RANKS 3 TIMEOUT 240 PROCESSORS 2)

# Overset phantoms under every OverlapRule against closed forms, serially and on
# 3 ranks (where Auto must pick Region Partition to resolve overlaps across ranks).
flowimaging_add_pvbatch_test(OversetOverlaps.Ranks1 test_overset_overlaps.py TIMEOUT 240)
flowimaging_add_pvbatch_test(OversetOverlaps.Ranks3 test_overset_overlaps.py RANKS 3 PROCESSORS 2)

# The DisplayRange field data against the rule computed in numpy, serially and on 3 ranks.
flowimaging_add_pvbatch_test(DisplayRange.Ranks1 test_display_range.py)
flowimaging_add_pvbatch_test(DisplayRange.Ranks3 test_display_range.py
  RANKS 3 TIMEOUT 180 PROCESSORS 2)
