# Each doctest TEST_CASE becomes its own ctest entry (doctest_discover_tests), so ctest -j runs
# them in parallel and a failure names the fact that failed.
include(${doctest_DIR}/doctest.cmake)

add_executable(silo_tests
  main.cpp
  test_contact_law.cpp
  test_contact_law_vectors.cpp
  test_binary_collision.cpp
  test_contact_submodels.cpp
  test_material_impacts.cpp
  test_contact_history.cpp
  test_sliding_disc.cpp
  test_free_fall_and_energy.cpp
  test_cell_list.cpp
  test_scenario.cpp
  test_silo_runs.cpp
  test_time_step_bounds.cpp
  test_stability_monitor.cpp
  test_checkpoint_resume.cpp
  test_hard_cases.cpp
  test_verification.cpp
  test_explicit_scene.cpp
  test_effects.cpp
  test_box2d_backend.cpp
  test_box2d_rigid_backend.cpp
  test_paper_fits.cpp
  test_coarse_graining.cpp
  test_time_series.cpp
  test_atomic_file.cpp
  test_sweep_tasks.cpp
  test_verlet_list.cpp
  test_thread_determinism.cpp
  test_block_cut.cpp
  test_startup_cpus.cpp
  test_scene_events.cpp
  test_golden_bits.cpp
  test_stationarity.cpp
  test_member_test.cpp
  test_convergence.cpp
  test_lammps_deck.cpp
  test_species.cpp
  test_angle_of_repose.cpp
  test_obstacles.cpp
  test_hopper.cpp
  test_clogging.cpp
  test_clogging_analysis.cpp
  test_filling_variants.cpp
  test_streamlines.cpp
  test_disc_overlap.cpp
)
target_link_libraries(silo_tests PRIVATE silo_report silo_verify silo_cluster doctest::doctest)
target_compile_options(silo_tests PRIVATE ${SILO_WARNINGS})
target_compile_definitions(silo_tests PRIVATE SILO_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
# Threads wait passively in the tests: ctest -j2 runs two tests with OpenMP teams on two cores,
# and spinning teams that share cores slow each other down by 10x (the determinism test and a
# two-thread member test together: 170 s spinning, 13 s passive). The bits do not depend on it.
set(SILO_TEST_ENVIRONMENT "OMP_WAIT_POLICY=passive")
# Each case is labelled by its doctest suite, fast or slow: ctest -L fast runs the quick set.
doctest_discover_tests(silo_tests ADD_LABELS 1 PROPERTIES ENVIRONMENT "${SILO_TEST_ENVIRONMENT}")

# The command line: bad input exits non-zero with a message naming the key.
add_test(NAME cli_rejects_bad_input
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_rejects_bad_input.sh $<TARGET_FILE:silo> ${CMAKE_CURRENT_SOURCE_DIR})
add_test(NAME cli_quiet_prints_only_errors_and_every_results_folder_keeps_a_run_log
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_quiet_and_run_log.sh $<TARGET_FILE:silo> ${CMAKE_SOURCE_DIR})
add_test(NAME readme_crosscheck_example_gives_a_verdict
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/readme_crosscheck_gives_a_verdict.sh $<TARGET_FILE:silo> ${CMAKE_SOURCE_DIR})
add_test(NAME cli_analysis_names_jammed_members_and_leaves_them_out
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_analysis_leaves_out_jams.sh $<TARGET_FILE:silo> ${CMAKE_SOURCE_DIR})
add_test(NAME cli_export_writes_the_scaled_profiles_and_the_field_and_the_example_plots_them
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_export.sh $<TARGET_FILE:silo> ${CMAKE_SOURCE_DIR})
add_test(NAME cli_install_puts_silo_and_its_scenarios_where_the_installed_silo_finds_them
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_install.sh $<TARGET_FILE:silo> ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR})
add_test(NAME shipped_study_reanalyses_to_the_committed_fits_and_plots
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/shipped_study_reanalyses.sh $<TARGET_FILE:silo> ${CMAKE_SOURCE_DIR})
add_test(NAME reproduction_page_regenerates_from_the_shipped_study
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/reproduction_page_regenerates.sh $<TARGET_FILE:silo> ${CMAKE_SOURCE_DIR})
add_test(NAME readme_commands_all_run
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/readme_commands.sh $<TARGET_FILE:silo> ${CMAKE_SOURCE_DIR})
add_test(NAME lammps_reproduces_native_pair_impact_and_sliding_to_rolling
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/lammps_reproduces_native_contacts.sh $<TARGET_FILE:silo> ${CMAKE_SOURCE_DIR})
set_tests_properties(lammps_reproduces_native_pair_impact_and_sliding_to_rolling PROPERTIES SKIP_RETURN_CODE 77)
add_test(NAME lammps_reproduces_hertz_the_tangential_spring_and_rolling_resistance
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/lammps_reproduces_material_laws.sh $<TARGET_FILE:silo> ${CMAKE_SOURCE_DIR})
set_tests_properties(lammps_reproduces_hertz_the_tangential_spring_and_rolling_resistance PROPERTIES SKIP_RETURN_CODE 77)
add_test(NAME crosscheck_native_agrees_with_lammps_and_sees_friction_removed
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/crosscheck_native_agrees_with_lammps.sh $<TARGET_FILE:silo>)
set_tests_properties(crosscheck_native_agrees_with_lammps_and_sees_friction_removed PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 600)
add_test(NAME crosscheck_lammps_agrees_on_hertz_mindlin_rolling_and_the_spring
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/crosscheck_material_laws_with_lammps.sh $<TARGET_FILE:silo>)
set_tests_properties(crosscheck_lammps_agrees_on_hertz_mindlin_rolling_and_the_spring PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 600)
add_test(NAME crosscheck_lammps_agrees_on_a_hopper_and_an_obstacle
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/crosscheck_hopper_and_obstacle_with_lammps.sh $<TARGET_FILE:silo>)
set_tests_properties(crosscheck_lammps_agrees_on_a_hopper_and_an_obstacle PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 600)
add_test(NAME cli_interrupt_checkpoints_and_resume_gives_the_same_profile
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_interrupt_and_resume.sh $<TARGET_FILE:silo>)
add_test(NAME cli_explicit_scenes_trajectories_and_verify
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_explicit_scenes.sh $<TARGET_FILE:silo> ${CMAKE_SOURCE_DIR})
add_test(NAME cli_dump_is_read_back_by_vtk_and_the_movie_plays
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_dump_and_movie.sh $<TARGET_FILE:silo> ${CMAKE_SOURCE_DIR})
set_tests_properties(cli_dump_is_read_back_by_vtk_and_the_movie_plays PROPERTIES SKIP_RETURN_CODE 77)
add_test(NAME cli_crosscheck_agrees_across_backends_and_catches_a_physics_change
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_crosscheck.sh $<TARGET_FILE:silo>)
add_test(NAME cli_sweep_analyze_and_plot_a_tiny_sweep
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_sweep_and_analyze.sh $<TARGET_FILE:silo>)
add_test(NAME cli_validates_every_shipped_scenario_and_sweep
         COMMAND bash -c "for f in ${CMAKE_SOURCE_DIR}/scenarios/*.json ${CMAKE_SOURCE_DIR}/scenarios/*/*.json ${CMAKE_SOURCE_DIR}/scenarios/*/*/*.json; do case $f in *.sweep.json) $<TARGET_FILE:silo> sweep $f --plan --speed 2e7 > /dev/null || exit 1;; *) $<TARGET_FILE:silo> validate $f > /dev/null || exit 1;; esac; done")
add_test(NAME cli_study_accuracy_runs_the_variants_against_a_fine_reference
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_study_accuracy.sh $<TARGET_FILE:silo>)
add_test(NAME cli_bench_reports_speed_phases_and_reuses_its_flowing_state
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_bench.sh $<TARGET_FILE:silo>)
# A real single-node Slurm (tests/slurm/start_slurm.sh): submit, cancel, requeue, reduce.
add_test(NAME cli_slurm_sweep_cancelled_and_requeued_task_gives_the_local_results
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_slurm_sweep.sh $<TARGET_FILE:silo> ${CMAKE_SOURCE_DIR})
set_tests_properties(cli_slurm_sweep_cancelled_and_requeued_task_gives_the_local_results
                     PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 400)

# Fuzz smoke run of the scenario loader (libFuzzer + ASan + UBSan, built with clang by the
# script; skipped, exit 77, where clang or its fuzzer runtime is missing).
add_test(NAME fuzz_smoke_scenario_loader_never_crashes
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/run_fuzz_smoke.sh ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR} 20)
set_tests_properties(fuzz_smoke_scenario_loader_never_crashes PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300)

# The same waiting for the command-line tests.
get_property(silo_cli_tests DIRECTORY PROPERTY TESTS)
set_tests_properties(${silo_cli_tests} PROPERTIES ENVIRONMENT "${SILO_TEST_ENVIRONMENT}")

# The layers include only downward (docs/ARCHITECTURE.md).
add_test(NAME materials_paper_silo_table_regenerates_from_its_data
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/materials_paper_silo_table_regenerates.sh $<TARGET_FILE:silo> ${CMAKE_SOURCE_DIR})
set_tests_properties(materials_paper_silo_table_regenerates_from_its_data PROPERTIES LABELS fast)
add_test(NAME clogging_page_regenerates_from_its_data
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/clogging_page_regenerates.sh $<TARGET_FILE:silo> ${CMAKE_SOURCE_DIR})
set_tests_properties(clogging_page_regenerates_from_its_data PROPERTIES LABELS fast)
add_test(NAME engine_files_stay_short
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/engine_files_stay_short.sh ${CMAKE_SOURCE_DIR})
set_tests_properties(engine_files_stay_short PROPERTIES LABELS fast)
add_test(NAME layers_include_only_downward
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/layers_include_only_downward.sh ${CMAKE_SOURCE_DIR})

# Labels: the quick set (ctest -L fast, about a minute on 2 cores) and the rest.
set_tests_properties(fuzz_smoke_scenario_loader_never_crashes
                     cli_slurm_sweep_cancelled_and_requeued_task_gives_the_local_results
                     cli_sweep_analyze_and_plot_a_tiny_sweep
                     cli_crosscheck_agrees_across_backends_and_catches_a_physics_change
                     crosscheck_native_agrees_with_lammps_and_sees_friction_removed
                     crosscheck_lammps_agrees_on_hertz_mindlin_rolling_and_the_spring
                     crosscheck_lammps_agrees_on_a_hopper_and_an_obstacle
                     readme_crosscheck_example_gives_a_verdict
                     PROPERTIES LABELS slow)
set_tests_properties(cli_rejects_bad_input cli_interrupt_checkpoints_and_resume_gives_the_same_profile
                     cli_explicit_scenes_trajectories_and_verify cli_dump_is_read_back_by_vtk_and_the_movie_plays
                     cli_validates_every_shipped_scenario_and_sweep cli_study_accuracy_runs_the_variants_against_a_fine_reference
                     cli_bench_reports_speed_phases_and_reuses_its_flowing_state layers_include_only_downward
                     cli_quiet_prints_only_errors_and_every_results_folder_keeps_a_run_log
                     cli_export_writes_the_scaled_profiles_and_the_field_and_the_example_plots_them
                     cli_analysis_names_jammed_members_and_leaves_them_out
                     cli_install_puts_silo_and_its_scenarios_where_the_installed_silo_finds_them
                     shipped_study_reanalyses_to_the_committed_fits_and_plots readme_commands_all_run
                     reproduction_page_regenerates_from_the_shipped_study
                     lammps_reproduces_native_pair_impact_and_sliding_to_rolling
                     PROPERTIES LABELS fast)

# docs/SCENARIO_KEYS.md is what `silo keys --markdown` prints, and docs/CLI.md holds every
# subcommand's --help: regenerate them (see each page's first lines) when a key or option changes.
add_test(NAME docs_scenario_keys_page_matches_the_schema
         COMMAND bash -c "$<TARGET_FILE:silo> keys --markdown | diff -u ${CMAKE_SOURCE_DIR}/docs/SCENARIO_KEYS.md -")
add_test(NAME docs_cli_page_matches_every_subcommands_help
         COMMAND bash ${CMAKE_SOURCE_DIR}/docs/make_cli_page.sh $<TARGET_FILE:silo> --check ${CMAKE_SOURCE_DIR}/docs/CLI.md)
add_test(NAME docs_state_the_figures_the_program_gives
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/docs_figures_agree.sh $<TARGET_FILE:silo> ${CMAKE_SOURCE_DIR})
add_test(NAME man_page_matches_every_subcommands_help
         COMMAND bash ${CMAKE_SOURCE_DIR}/docs/make_man_page.sh $<TARGET_FILE:silo> --check ${CMAKE_SOURCE_DIR}/packaging/silo.1)
set_tests_properties(docs_scenario_keys_page_matches_the_schema docs_cli_page_matches_every_subcommands_help
                     man_page_matches_every_subcommands_help docs_state_the_figures_the_program_gives PROPERTIES LABELS fast)

# The Python module: each file of tests/python/ a ctest (pytest), against the package as built
# in build/python and the silo binary it is compared with.
if(SILO_PYTHON)
  file(GLOB python_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/python/test_*.py)
  foreach(f ${python_tests})
    get_filename_component(name ${f} NAME_WE)
    add_test(NAME python_${name} COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${f})
    set_tests_properties(python_${name} PROPERTIES LABELS fast
                         ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/python;SILO=$<TARGET_FILE:silo>;PYTHONDONTWRITEBYTECODE=1")
  endforeach()
endif()
