# The Python module `baton` (docs/python.md): the extension baton._baton (pybind11) and the
# pure-Python package around it. In the build tree it is in ${CMAKE_BINARY_DIR}/python
# (PYTHONPATH=build/release/python); `cmake --install` puts it into the prefix's site-packages for
# ${Python_EXECUTABLE} (BATON_PYTHON_INSTALL_DIR, relative to the prefix).
set(package_dir ${CMAKE_CURRENT_BINARY_DIR}/baton)

# NO_EXTRAS: no LTO (the library it links is not LTO-built; its serial LTRANS link took a minute
# and warned) and no stripping.
pybind11_add_module(baton_python MODULE NO_EXTRAS
  src/module.cpp src/bind_expr.cpp src/bind_model.cpp src/bind_task.cpp src/bind_control.cpp
  src/bind_qp.cpp src/bind_handover.cpp src/bind_sim.cpp)
target_link_libraries(baton_python PRIVATE baton::baton)
target_include_directories(baton_python PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
set_target_properties(baton_python PROPERTIES OUTPUT_NAME _baton
  LIBRARY_OUTPUT_DIRECTORY ${package_dir})
baton_set_compile_options(baton_python)

# The pure-Python files, copied beside the extension at build time.
set(python_sources __init__.py campaign.py cluster.py recording.py)
foreach(file IN LISTS python_sources)
  configure_file(baton/${file} ${package_dir}/${file} COPYONLY)
endforeach()

# site-packages relative to the prefix: Debian's default scheme (posix_local) puts it under
# <prefix>/local/...; with the prefix /usr/local that is <prefix>/lib/python3.X/dist-packages.
execute_process(
  COMMAND ${Python_EXECUTABLE} -c
    "import sysconfig; p = sysconfig.get_path('platlib', vars={'base': '@', 'platbase': '@'}); p = p[2:]; print(p[6:] if sysconfig.get_default_scheme() == 'posix_local' and p.startswith('local/') else p)"
  OUTPUT_VARIABLE python_site OUTPUT_STRIP_TRAILING_WHITESPACE COMMAND_ERROR_IS_FATAL ANY)
set(BATON_PYTHON_INSTALL_DIR ${python_site} CACHE STRING
  "Where `cmake --install` puts the Python package, relative to the prefix")

# The models: the source tree's for the build tree's package; for the installed one, the
# installed share folder, found from the package's own place (so `--prefix` at install works).
set(BATON_PYTHON_MODELS_EXPR "'${PROJECT_SOURCE_DIR}/models'")
configure_file(baton/_config.py.in ${package_dir}/_config.py @ONLY)
file(RELATIVE_PATH models_from_package /prefix/${BATON_PYTHON_INSTALL_DIR}/baton
  /prefix/${CMAKE_INSTALL_DATADIR}/baton/models)
set(BATON_PYTHON_MODELS_EXPR
  "os.path.normpath(os.path.join(os.path.dirname(__file__), '${models_from_package}'))")
configure_file(baton/_config.py.in ${CMAKE_CURRENT_BINARY_DIR}/install/_config.py @ONLY)

install(TARGETS baton_python LIBRARY DESTINATION ${BATON_PYTHON_INSTALL_DIR}/baton)
list(TRANSFORM python_sources PREPEND ${CMAKE_CURRENT_SOURCE_DIR}/baton/)
install(FILES ${python_sources} ${CMAKE_CURRENT_BINARY_DIR}/install/_config.py
  DESTINATION ${BATON_PYTHON_INSTALL_DIR}/baton)
