# SPDX-License-Identifier: MIT
# Run by `cmake --install` (through install(CODE) in packaging/debian.cmake) for one
# package's component: runs the install rules of some build folders, which name no
# component of their own, into a staging folder of the build tree, and installs from
# there the files that belong to this package (nothing else in the prefix is touched).
#   XPLORE_STAGE_COMPONENT  the component (the package) being installed
#   XPLORE_STAGE_DIRS       build folders whose cmake_install.cmake to run
#   XPLORE_STAGE_AREA       the staging folder (emptied first)
#   XPLORE_STAGE_KEEP       regex: of the files those install, take the matching ones only
#   XPLORE_STAGE_DROP       regex: of the files those install, leave the matching ones out
# A plain `cmake --install` (every component) installs those rules already: nothing here.
if(NOT CMAKE_INSTALL_COMPONENT STREQUAL XPLORE_STAGE_COMPONENT)
  return()
endif()

# the rules, into the staging folder (no DESTDIR, no manifest entries)
set(_xplore_prefix "${CMAKE_INSTALL_PREFIX}")
set(_xplore_manifest "${CMAKE_INSTALL_MANIFEST_FILES}")
set(_xplore_destdir "$ENV{DESTDIR}")
set(ENV{DESTDIR} "")
if(NOT XPLORE_STAGE_AREA)
  message(FATAL_ERROR "stage_component.cmake: XPLORE_STAGE_AREA is not set")
endif()
file(REMOVE_RECURSE "${XPLORE_STAGE_AREA}")
set(CMAKE_INSTALL_PREFIX "${XPLORE_STAGE_AREA}")
set(CMAKE_INSTALL_COMPONENT Unspecified)
foreach(_xplore_dir IN LISTS XPLORE_STAGE_DIRS)
  include("${_xplore_dir}/cmake_install.cmake")
endforeach()
set(CMAKE_INSTALL_COMPONENT "${XPLORE_STAGE_COMPONENT}")
set(CMAKE_INSTALL_PREFIX "${_xplore_prefix}")
set(CMAKE_INSTALL_MANIFEST_FILES "${_xplore_manifest}")
set(ENV{DESTDIR} "${_xplore_destdir}")

# this package's files, into the prefix (links stay links, modes stay as installed)
file(GLOB_RECURSE _xplore_files LIST_DIRECTORIES false RELATIVE "${XPLORE_STAGE_AREA}" "${XPLORE_STAGE_AREA}/*")
list(SORT _xplore_files)
foreach(_xplore_file IN LISTS _xplore_files)
  if(DEFINED XPLORE_STAGE_KEEP AND NOT "/${_xplore_file}" MATCHES "${XPLORE_STAGE_KEEP}")
    continue()
  endif()
  if(DEFINED XPLORE_STAGE_DROP AND "/${_xplore_file}" MATCHES "${XPLORE_STAGE_DROP}")
    continue()
  endif()
  get_filename_component(_xplore_sub "${_xplore_file}" DIRECTORY)
  file(INSTALL DESTINATION "${CMAKE_INSTALL_PREFIX}/${_xplore_sub}" TYPE FILE USE_SOURCE_PERMISSIONS
       FILES "${XPLORE_STAGE_AREA}/${_xplore_file}")
endforeach()
unset(XPLORE_STAGE_KEEP)
unset(XPLORE_STAGE_DROP)
