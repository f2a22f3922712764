name: Ã( ¡
duration: 5
