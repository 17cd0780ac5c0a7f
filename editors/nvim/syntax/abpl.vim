" Vim syntax file for ABPL (A Better Planning Language). The language server adds semantic highlighting.
if exists("b:current_syntax")
  finish
endif

syntax keyword abplDeclaration type object group property action goal
syntax keyword abplStatement pre post step with after import
syntax keyword abplConstant True False None
syntax keyword abplBuiltinType bool Object
syntax match abplNumber "\<[0-9]\+\>"
syntax match abplOperator "==\|!=\|="
syntax region abplString start=+"+ end=+"+ oneline
syntax match abplComment "//.*$" contains=@Spell
syntax match abplComment "#.*$" contains=@Spell
syntax region abplComment start="/\*" end="\*/" contains=@Spell
syntax match abplTypeName "\<[A-Z][A-Za-z0-9_]*\>"

highlight default link abplDeclaration Keyword
highlight default link abplStatement Statement
highlight default link abplConstant Constant
highlight default link abplBuiltinType Type
highlight default link abplTypeName Type
highlight default link abplNumber Number
highlight default link abplOperator Operator
highlight default link abplString String
highlight default link abplComment Comment

let b:current_syntax = "abpl"
