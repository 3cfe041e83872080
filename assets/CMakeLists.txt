# assets: aircraft models and their generator (filled by the render work)
