// eslint's recommended rules for the page's own JavaScript (ES modules in a browser).
import js from "@eslint/js";
import globals from "globals";

export default [
  js.configs.recommended,
  {
    languageOptions: { ecmaVersion: 2022, sourceType: "module", globals: globals.browser },
    rules: { "no-unused-vars": "error", eqeqeq: "error", "prefer-const": "error" },
  },
];
