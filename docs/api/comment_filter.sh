#!/bin/sh
# Doxygen's INPUT_FILTER for the public headers: their `//` comments are the documentation, so each
# comment line is read as `///` (the block under `#pragma once` documents the file) and a comment
# after a member on its line as `///<`; closing-brace comments (`}  // namespace cdm`) stay plain.
exec sed -E \
  -e '/^#pragma once$/a /// \\file' \
  -e '/^[[:space:]]*\}[[:space:]]*\/\/ /b' \
  -e 's#^([[:space:]]*)//( |$)#\1///\2#' \
  -e 's#([;,{])([[:space:]]+)//( |$)#\1\2///<\3#' \
  "$1"
