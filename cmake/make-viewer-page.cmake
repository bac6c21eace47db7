# Builds the self-contained viewer page: inlines three.js and viewer.js into viewer/template.html.
#
#   cmake -DTEMPLATE=viewer/template.html -DVIEWER_JS=viewer/viewer.js
#         -DTHREE_JS=viewer/node_modules/three/build/three.module.js
#         -DOUT=build/viewer_page.html -P cmake/make-viewer-page.cmake
#
# three.js ships no classic single-file build any more (build/three.cjs only re-exports the ES
# module), so this script turns its two ES modules, build/three.module.js and the
# build/three.core.js it imports, into one classic script that sets window.THREE: each module
# body runs in its own strict function scope (their private top-level names collide), the
# import becomes a destructuring of the core's exports and every export statement a return. The
# page then opens from file:// with no network and no module loading. The layout of the two
# files is checked exactly, so a three.js release that changes it fails here, not in the browser.
#
# The page keeps one placeholder, which `flexframe view` replaces with the data object literal.

cmake_minimum_required(VERSION 3.16)

foreach(var TEMPLATE VIEWER_JS THREE_JS OUT)
  if(NOT DEFINED ${var} OR "${${var}}" STREQUAL "")
    message(FATAL_ERROR "make-viewer-page.cmake: -D${var}=... is required")
  endif()
endforeach()

get_filename_component(three_dir "${THREE_JS}" DIRECTORY)
set(THREE_CORE_JS "${three_dir}/three.core.js")
if(NOT EXISTS "${THREE_JS}" OR NOT EXISTS "${THREE_CORE_JS}")
  message(FATAL_ERROR
    "three.js not found at ${THREE_JS}: run scripts/install-deps.sh (npm ci in viewer/)")
endif()
foreach(file "${TEMPLATE}" "${VIEWER_JS}")
  if(NOT EXISTS "${file}")
    message(FATAL_ERROR "make-viewer-page.cmake: ${file} not found")
  endif()
endforeach()

# The placeholders: the data one is left in the page, the other two are replaced here.
set(data_placeholder "/*FLEXFRAME_DATA*/null")
set(data_script "<script>window.FLEXFRAME_DATA = ${data_placeholder};</script>")
set(three_placeholder "/*FLEXFRAME_THREE_JS*/")
set(viewer_placeholder "/*FLEXFRAME_VIEWER_JS*/")

# Sets ${out} to the number of occurrences of the string needle in text.
function(count_occurrences out text needle)
  string(LENGTH "${text}" text_length)
  string(LENGTH "${needle}" needle_length)
  string(REPLACE "${needle}" "" rest "${text}")
  string(LENGTH "${rest}" rest_length)
  math(EXPR n "(${text_length} - ${rest_length}) / ${needle_length}")
  set(${out} ${n} PARENT_SCOPE)
endfunction()

# Fails unless the string needle occurs exactly `expected` times in the text read from `what`.
function(require_count what text needle expected)
  count_occurrences(n "${text}" "${needle}")
  if(NOT n EQUAL expected)
    message(FATAL_ERROR
      "make-viewer-page.cmake: ${what} contains '${needle}' ${n} times, expected ${expected}")
  endif()
endfunction()

# Fails unless the regular expression matches exactly once in the text read from `what`. (Not
# with REGEX MATCHALL: its result is a list, and a match with a semicolon would count twice.)
function(require_one_match what text regex)
  string(REGEX MATCH "${regex}" first "${text}")
  set(second "")
  if(NOT first STREQUAL "")
    string(FIND "${text}" "${first}" at)
    string(LENGTH "${first}" length)
    math(EXPR after "${at} + ${length}")
    string(SUBSTRING "${text}" ${after} -1 rest)
    string(REGEX MATCH "${regex}" second "${rest}")
  endif()
  if(first STREQUAL "" OR NOT second STREQUAL "")
    message(FATAL_ERROR "make-viewer-page.cmake: ${what} is not three.js's ES module build of the "
      "expected layout ('${regex}' must match exactly once)")
  endif()
endfunction()

file(READ "${TEMPLATE}" page)
require_count("${TEMPLATE}" "${page}" "${data_placeholder}" 1)
require_count("${TEMPLATE}" "${page}" "${data_script}" 1)
require_count("${TEMPLATE}" "${page}" "${three_placeholder}" 1)
require_count("${TEMPLATE}" "${page}" "${viewer_placeholder}" 1)

# three.core.js: its only module statement is the final `export { A, B, ... };`.
file(READ "${THREE_CORE_JS}" core)
set(core_export "\nexport {([^}]*)};")
require_one_match("${THREE_CORE_JS}" "${core}" "${core_export}")
string(REGEX REPLACE "${core_export}" "\nreturn {\\1};" core "${core}")

# three.module.js: one import from the core, one re-export from it, and its own final export.
file(READ "${THREE_JS}" module)
set(module_import "\nimport {([^}]*)} from './three.core.js';")
set(module_reexport "\nexport {([^}]*)} from './three.core.js';")
set(module_export "\nexport {([^}]*)};")
require_one_match("${THREE_JS}" "${module}" "${module_import}")
require_one_match("${THREE_JS}" "${module}" "${module_reexport}")
string(REGEX REPLACE "${module_import}" "\nconst {\\1} = flexframeThreeCore;" module "${module}")
string(REGEX REPLACE "${module_reexport}"
  "\nconst flexframeThreeReexports = (({\\1}) => ({\\1}))(flexframeThreeCore);" module "${module}")
require_one_match("${THREE_JS}" "${module}" "${module_export}")
string(REGEX REPLACE "${module_export}" "\nreturn Object.assign(flexframeThreeReexports, {\\1});"
  module "${module}")

# No other import or export statement may be left (a release with more of them fails here).
foreach(part core module)
  string(REGEX MATCH "\n(import|export)[ {*]" left "${${part}}")
  if(NOT left STREQUAL "")
    message(FATAL_ERROR "make-viewer-page.cmake: three.js's ${part} module has a module "
      "statement this script does not convert: '${left}'")
  endif()
endforeach()

set(three "/* three.js (MIT licence, see the @license headers below): build/three.core.js and \
build/three.module.js made one classic script by make-viewer-page.cmake */
window.THREE = (function () {
'use strict';
const flexframeThreeCore = (function () {
'use strict';
${core}
})();
return (function () {
'use strict';
${module}
})();
})();
")

file(READ "${VIEWER_JS}" viewer)

# The inlined scripts must not contain a placeholder (the data one must stay the page's only
# occurrence, since `flexframe view` replaces the first), nor `<!--`, which changes how the
# HTML parser ends a script element. `</script` would end it: it becomes `<\/script`, which
# means the same in JavaScript strings, regular expressions and comments.
foreach(part three viewer)
  foreach(placeholder "${data_placeholder}" "${three_placeholder}" "${viewer_placeholder}")
    require_count("the ${part} script" "${${part}}" "${placeholder}" 0)
  endforeach()
  require_count("the ${part} script" "${${part}}" "<!--" 0)
  string(REGEX REPLACE "</([Ss][Cc][Rr][Ii][Pp][Tt])" "<\\\\/\\1" ${part} "${${part}}")
endforeach()

string(REPLACE "${three_placeholder}" "${three}" page "${page}")
string(REPLACE "${viewer_placeholder}" "${viewer}" page "${page}")

# Written under a temporary name and renamed, so that an interrupted run leaves no partial page.
file(WRITE "${OUT}.tmp" "${page}")
file(RENAME "${OUT}.tmp" "${OUT}")
