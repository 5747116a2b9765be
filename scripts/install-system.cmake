# SPDX-License-Identifier: Apache-2.0
# The install steps that depend on the prefix given at install time (`cmake --install BUILD --prefix P`):
# the systemd unit names the installed binary and config, and /etc/followd/followd.yaml and the cameras'
# camera_info files are installed without ever replacing a file the user has edited (the new defaults then go
# beside it as NAME.dist).
# Run by `cmake --install` with -DPREFIX=<install prefix> -DSOURCE_DIR=<source tree>; DESTDIR is honoured.
if(PREFIX STREQUAL "/usr")
  set(confdir "/etc/followd")  # the FHS place for a /usr install, as GNUInstallDirs does
else()
  set(confdir "${PREFIX}/etc/followd")
endif()
set(root "$ENV{DESTDIR}")

# The unit, with the paths of this install.
set(BINDIR "${PREFIX}/bin")
set(CONFDIR "${confdir}")
set(unit "${root}${PREFIX}/lib/systemd/system/followd.service")
configure_file("${SOURCE_DIR}/systemd/followd.service" "${unit}.tmp" @ONLY)
file(RENAME "${unit}.tmp" "${unit}")
message(STATUS "Installing: ${unit}")

# The config.
# The config and the cameras' nominal intrinsics (replaced by `followd calibrate fisheye`'s): each installed
# without ever replacing a file the user has edited (the new one then goes beside it as NAME.dist).
foreach(name followd.yaml camera-front.yaml camera-rear.yaml)
  if(name STREQUAL "followd.yaml")
    set(src "${SOURCE_DIR}/config/followd.yaml")
  else()
    set(src "${SOURCE_DIR}/config/camera-nominal.yaml")
  endif()
  set(dest "${root}${confdir}/${name}")
  if(EXISTS "${dest}")
    file(SHA256 "${dest}" installed)
    file(SHA256 "${src}" shipped)
    if(installed STREQUAL shipped)
      message(STATUS "Up-to-date: ${dest}")
    else()
      file(COPY_FILE "${src}" "${dest}.dist.tmp")
      file(RENAME "${dest}.dist.tmp" "${dest}.dist")
      message(STATUS "Kept the edited ${dest}; the new defaults are in ${dest}.dist")
    endif()
  else()
    file(MAKE_DIRECTORY "${root}${confdir}")
    file(COPY_FILE "${src}" "${dest}.tmp")
    file(RENAME "${dest}.tmp" "${dest}")
    message(STATUS "Installing: ${dest}")
  endif()
endforeach()
