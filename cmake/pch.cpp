// The source of wncs_pch (CMakeLists.txt): it only carries the precompiled header the libraries reuse.
