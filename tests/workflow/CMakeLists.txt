# workflow/Snakefile: the job lists of the CI study, of a study using every rule, and of the Slurm
# profile, by `snakemake -n` (no tool runs; skipped without snakemake). Label "lint": nothing a
# sanitizer can see.
add_test(NAME workflow.dry_run
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/dry_run.sh ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR}/bin
                 ${CMAKE_CURRENT_BINARY_DIR}/dry_run_scratch)
set_tests_properties(workflow.dry_run PROPERTIES LABELS "lint" SKIP_RETURN_CODE 77 TIMEOUT 120)

# The reproduction report (workflow/scripts/report.py) rendered by headless Chromium; skipped
# without chromium or python3-yaml.
add_test(NAME workflow.report_page
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/report_page.sh ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR}/bin
                 ${CMAKE_CURRENT_BINARY_DIR}/report_page_scratch)
set_tests_properties(workflow.report_page PROPERTIES LABELS "lint" SKIP_RETURN_CODE 77 TIMEOUT 120)

# The CDSFusion Tables 6-7 analogue from constructed segment / fuse_tsdf / semantic_map run.json
# files (paper_tables.py, no tool runs); skipped without python3-yaml.
add_test(NAME workflow.semantic_table
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/semantic_table.sh ${CMAKE_SOURCE_DIR}
                 ${CMAKE_CURRENT_BINARY_DIR}/semantic_table_scratch)
set_tests_properties(workflow.semantic_table PROPERTIES LABELS "lint" SKIP_RETURN_CODE 77 TIMEOUT 60)
