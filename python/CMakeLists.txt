# The Python module `baton` (docs/python.md): the extension baton._baton (pybind11) and the
# pure-Python package around it. In the build tree it is in ${CMAKE_BINARY_DIR}/python
# (PYTHONPATH=build/release/python); `cmake --install` puts it into the prefix's site-packages for
# ${Python_EXECUTABLE} (BATON_PYTHON_INSTALL_DIR, relative to the prefix).
set(package_dir ${CMAKE_CURRENT_BINARY_DIR}/baton)

pybind11_add_module(baton_python MODULE
  src/module.cpp src/bind_expr.cpp src/bind_model.cpp src/bind_task.cpp src/bind_control.cpp
  src/bind_qp.cpp src/bind_handover.cpp src/bind_sim.cpp)
target_link_libraries(baton_python PRIVATE baton::baton)
target_include_directories(baton_python PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
set_target_properties(baton_python PROPERTIES OUTPUT_NAME _baton
  LIBRARY_OUTPUT_DIRECTORY ${package_dir})
baton_set_compile_options(baton_python)

# The pure-Python files, copied beside the extension at build time; _config.py says where the
# models are (the source tree here, the installed share folder after `cmake --install`).
set(python_sources __init__.py campaign.py recording.py)
foreach(file IN LISTS python_sources)
  configure_file(baton/${file} ${package_dir}/${file} COPYONLY)
endforeach()
set(BATON_PYTHON_MODELS_DIR ${PROJECT_SOURCE_DIR}/models)
configure_file(baton/_config.py.in ${package_dir}/_config.py @ONLY)

# site-packages relative to the prefix: Debian's default scheme (posix_local) puts it under
# <prefix>/local/...; with the prefix /usr/local that is <prefix>/lib/python3.X/dist-packages.
execute_process(
  COMMAND ${Python_EXECUTABLE} -c
    "import sysconfig; p = sysconfig.get_path('platlib', vars={'base': '@', 'platbase': '@'}); p = p[2:]; print(p[6:] if sysconfig.get_default_scheme() == 'posix_local' and p.startswith('local/') else p)"
  OUTPUT_VARIABLE python_site OUTPUT_STRIP_TRAILING_WHITESPACE COMMAND_ERROR_IS_FATAL ANY)
set(BATON_PYTHON_INSTALL_DIR ${python_site} CACHE STRING
  "Where `cmake --install` puts the Python package, relative to the prefix")

# The installed package finds the models relative to itself, so the prefix can move (cmake
# --install --prefix DIR, a staged package).
file(RELATIVE_PATH BATON_PYTHON_MODELS_DIR /prefix/${BATON_PYTHON_INSTALL_DIR}/baton
  /prefix/${CMAKE_INSTALL_DATADIR}/baton/models)
configure_file(baton/_config.py.in ${CMAKE_CURRENT_BINARY_DIR}/install/_config.py @ONLY)

install(TARGETS baton_python LIBRARY DESTINATION ${BATON_PYTHON_INSTALL_DIR}/baton)
list(TRANSFORM python_sources PREPEND ${CMAKE_CURRENT_SOURCE_DIR}/baton/)
install(FILES ${python_sources} ${CMAKE_CURRENT_BINARY_DIR}/install/_config.py
  DESTINATION ${BATON_PYTHON_INSTALL_DIR}/baton)
