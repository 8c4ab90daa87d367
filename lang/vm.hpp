// Peer models: the `.vm` text format of the Fidget and MPR projects, translated to isf source text, so
// that isf can be measured on the same models as its peers (lang/REFERENCE.md, "Peer models (.vm)").
//
// A .vm file is one SSA clause per line, `ID OPCODE OPERANDS...` (`_1a mul _0 _19`, `_5 const 0.5`,
// `_0 var-x`); the last clause is the function value; lines that start with `#` are comments.
#pragma once
#include <string>

namespace isf {

// Whether path names a .vm file, by its extension in any case (as Fidget tells the format).
bool is_vm_path(const std::string& path);

// Translates the .vm text of the file `name` into isf source text, isf_out.  Line numbers are kept:
// the clause on line N becomes the global `let` on line N (a comment becomes a `//` comment, a blank
// line stays blank), so that every diagnostic of the isf compiler still points at the right .vm line.
// After the last line come the surface and the scene: a camera that frames Fidget's view of the model
// (its "Recommended render settings" comment applied), a light, an 800 x 600 image and bounds.  The
// surface is the last clause, cut (cut = true) at the cube that Fidget renders, as the intersection
// (max) with that cube; or the last clause alone.  The whole file is checked first; on the first problem (an unknown or unsupported opcode,
// a wrong number of operands, a name used before its definition or defined twice, a bad constant, no
// clause at all, a malformed settings comment) it returns false and sets `error` to a diagnostic in the
// compiler's format: "name:line:col: error: message", the source line and a caret, ending in a newline.
bool vm_to_isf(const std::string& name, const std::string& text, std::string& isf_out, std::string& error,
               bool cut = true);

} // namespace isf
