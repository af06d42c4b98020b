"""Tables, figures and the generated reports/README.md."""
