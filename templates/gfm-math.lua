-- pandoc Lua filter: GitHub's math syntax in Markdown as pandoc math, for pandoc older than
-- 3.1 (newer pandoc reads it itself with -f gfm): ```math blocks become display math and
-- $`...`$ inline math. Usage:
--   pandoc -f gfm --lua-filter "$(kinematics-report --pandoc-filter)" report.md -o report.html

function CodeBlock(block)
  if block.classes[1] == "math" then
    return pandoc.Para({pandoc.Math("DisplayMath", block.text)})
  end
end

function Inlines(inlines)
  local i = 2
  while i < #inlines do
    local before, code, after = inlines[i - 1], inlines[i], inlines[i + 1]
    if code.t == "Code" and before.t == "Str" and after.t == "Str"
        and before.text:sub(-1) == "$" and after.text:sub(1, 1) == "$" then
      before.text = before.text:sub(1, -2)
      after.text = after.text:sub(2)
      inlines[i] = pandoc.Math("InlineMath", code.text)
    end
    i = i + 1
  end
  return inlines
end
