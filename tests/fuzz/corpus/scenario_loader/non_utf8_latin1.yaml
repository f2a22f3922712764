name: "café"
duration: 5
