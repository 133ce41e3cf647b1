method: ransac
