name: bom
duration: 5
