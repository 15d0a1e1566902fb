"""Built-in XML templates of the generated behavior trees (see docs/generate.md)."""
