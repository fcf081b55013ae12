# The API reference: Doxygen over include/baton with docs/api/mainpage.md (the layer diagram,
# links to docs/*.md) as its main page. `cmake --build --preset release --target docs` writes
# build/release/docs/html/index.html. Every undocumented public member is a warning and any
# warning fails the target (WARN_AS_ERROR = FAIL_ON_WARNINGS: doxygen lists them all first); the
# ctest `docs.api_reference` (label docs) runs the same, so the test command fails on one.
set(BATON_DOCS_OUTPUT ${PROJECT_BINARY_DIR}/docs)
file(GLOB docs_pages CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/docs/*.md)
list(JOIN docs_pages " " BATON_DOCS_PAGES)
if(TARGET Doxygen::dot)
  set(BATON_DOCS_HAVE_DOT YES)
else()
  set(BATON_DOCS_HAVE_DOT NO)
endif()
configure_file(Doxyfile.in ${BATON_DOCS_OUTPUT}/Doxyfile @ONLY)

add_custom_target(docs
  COMMAND Doxygen::doxygen ${BATON_DOCS_OUTPUT}/Doxyfile
  WORKING_DIRECTORY ${BATON_DOCS_OUTPUT}
  COMMENT "API reference: ${BATON_DOCS_OUTPUT}/html/index.html"
  VERBATIM)

if(BATON_BUILD_TESTS)
  add_test(NAME docs.api_reference COMMAND Doxygen::doxygen ${BATON_DOCS_OUTPUT}/Doxyfile
    WORKING_DIRECTORY ${BATON_DOCS_OUTPUT})
  set_tests_properties(docs.api_reference PROPERTIES LABELS docs)
endif()
