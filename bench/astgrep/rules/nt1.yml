# NT101/NT102: sin|cos|tan of asin|acos|atan (f/l suffixes, std:: or glm:: spellings).
# The outer callee is matched by regex first: most call_expressions fail there, cheaply.
id: nt101-nt102-trig-of-inverse
language: cpp
severity: warning
message: trig of an inverse trig function
rule:
  kind: call_expression
  all:
    - has:
        field: function
        regex: '^((std|glm)::)?(sin|cos|tan)[fl]?$'
    - has:
        field: arguments
        has:
          kind: call_expression
          has:
            field: function
            regex: '^((std|glm)::)?a(sin|cos|tan)[fl]?$'
---
# NT103: sin|cos|tan of atan2(y, x).
id: nt103-trig-of-atan2
language: cpp
severity: warning
message: trig of atan2
rule:
  kind: call_expression
  all:
    - has:
        field: function
        regex: '^((std|glm)::)?(sin|cos|tan)[fl]?$'
    - has:
        field: arguments
        has:
          kind: call_expression
          has:
            field: function
            regex: '^((std|glm)::)?atan2[fl]?$'
---
# NT104: a half or double angle of an inverse: sin(2 * acos(x)), cos(acos(c) / 2), ...
# The factor is a literal 2 or 0.5 beside the inner call (`acos(c) / 3` is no half angle).
id: nt104-trig-of-multiple-of-inverse
language: cpp
severity: warning
message: trig of a multiple of an inverse trig function
rule:
  kind: call_expression
  all:
    - has:
        field: function
        regex: '^((std|glm)::)?(sin|cos|tan)[fl]?$'
    - has:
        field: arguments
        has:
          kind: binary_expression
          all:
            - has:
                kind: number_literal
                regex: '^(2(\.0*)?|0?\.50*)[fFlL]?$'
            - has:
                kind: call_expression
                has:
                  field: function
                  regex: '^((std|glm)::)?a(sin|cos|tan)[fl]?$'
