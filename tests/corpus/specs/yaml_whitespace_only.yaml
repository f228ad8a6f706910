# defect: only whitespace
   

  
