duration: 5
ego:
	shape: car
