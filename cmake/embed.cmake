# isf_embed(OUT_CPP SYMBOL INPUT): generate a C++ file that defines
#   extern const unsigned char SYMBOL[]; extern const unsigned long SYMBOL_size;
# holding the bytes of INPUT (text or binary), regenerated when INPUT changes.
set(ISF_EMBED_SCRIPT ${CMAKE_CURRENT_LIST_DIR}/embed_file.cmake)
function(isf_embed out_cpp symbol input)
  add_custom_command(
    OUTPUT ${out_cpp}
    COMMAND ${CMAKE_COMMAND} -DINPUT=${input} -DOUTPUT=${out_cpp} -DSYMBOL=${symbol} -P ${ISF_EMBED_SCRIPT}
    DEPENDS ${input} ${ISF_EMBED_SCRIPT}
    COMMENT "Embedding ${input}"
    VERBATIM)
endfunction()
