# Turn a text file into a C++ raw string literal named kPaperToml.
file(READ ${IN} content)
file(WRITE ${OUT} "constexpr std::string_view kPaperToml = R\"wncs_toml(${content})wncs_toml\";\n")
