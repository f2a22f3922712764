duraton: 5
ego: {shap: car}
sensors:
  - {x: 1, colour: red}
