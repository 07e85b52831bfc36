def write_reports(design, out):
    pass
